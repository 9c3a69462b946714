cmake_minimum_required(VERSION 3.25)
project(rotoropt VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(ROTOROPT_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(ROTOROPT_BENCHMARKS "Build the Google Benchmark programs in bench/" ON)
option(ROTOROPT_PYTHON "Build the Python package (its pybind11 core) into build/python/rotoropt" ON)
option(ROTOROPT_FUZZ "Build the libFuzzer target in fuzz/ (needs clang; scripts/ci_fuzz.sh)" OFF)

add_compile_options(-Wall -Wextra)
if(ROTOROPT_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  # For the tests' lighter sanitized runs, with either compiler (clang does not define
  # __SANITIZE_ADDRESS__).
  add_compile_definitions(ROTOROPT_SANITIZED=1)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(NLopt 2.7 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
find_package(SQLite3 REQUIRED)
# oneTBB: the flight conditions of a design and the points of a sweep, analysed in parallel.
find_package(TBB REQUIRED)

# report/report_page.py, report/report_sweep.py, report/report_study.py and report/figures.py, the
# script of `rotoropt report`, embedded in the program as one string.
set(ROTOROPT_GENERATED ${CMAKE_BINARY_DIR}/generated)
add_custom_command(
  OUTPUT ${ROTOROPT_GENERATED}/rotoropt/report/figures_py.hpp
  COMMAND ${CMAKE_COMMAND}
          "-DPREPEND=${CMAKE_SOURCE_DIR}/src/rotoropt/report/report_page.py,${CMAKE_SOURCE_DIR}/src/rotoropt/report/report_sweep.py,${CMAKE_SOURCE_DIR}/src/rotoropt/report/report_study.py"
          -DINPUT=${CMAKE_SOURCE_DIR}/src/rotoropt/report/figures.py
          -DOUTPUT=${ROTOROPT_GENERATED}/rotoropt/report/figures_py.hpp -DNAME=kFiguresPy
          -P ${CMAKE_SOURCE_DIR}/cmake/embed_text.cmake
  DEPENDS src/rotoropt/report/report_page.py src/rotoropt/report/report_sweep.py
          src/rotoropt/report/report_study.py src/rotoropt/report/figures.py cmake/embed_text.cmake
  COMMENT "Embedding report/report_page.py, report/report_sweep.py, report/report_study.py and report/figures.py")

file(GLOB_RECURSE ROTOROPT_SOURCES CONFIGURE_DEPENDS src/rotoropt/*.cpp)
add_library(rotoropt_lib STATIC ${ROTOROPT_SOURCES} ${ROTOROPT_GENERATED}/rotoropt/report/figures_py.hpp)
target_include_directories(rotoropt_lib PUBLIC $<BUILD_INTERFACE:${CMAKE_SOURCE_DIR}/src> $<INSTALL_INTERFACE:include>
                                        PRIVATE ${ROTOROPT_GENERATED})
target_compile_features(rotoropt_lib PUBLIC cxx_std_20)
# Position-independent, so that the Python module links the same library; installed as
# librotoropt.a, the target rotoropt::rotoropt of the CMake package.
set_target_properties(rotoropt_lib PROPERTIES POSITION_INDEPENDENT_CODE ON OUTPUT_NAME rotoropt EXPORT_NAME
                                                                                      rotoropt)
# ... without giving up inlining within the library (as -fPIE, which the program would use anyway).
target_compile_options(rotoropt_lib PRIVATE -fno-semantic-interposition)
target_link_libraries(rotoropt_lib PUBLIC Eigen3::Eigen fmt::fmt nlohmann_json::nlohmann_json ${CMAKE_DL_LIBS}
                                         PRIVATE tomlplusplus::tomlplusplus NLopt::nlopt SQLite::SQLite3 TBB::tbb)

# IPOPT's adapter, a module the optimizer opens at run time when IPOPT is asked for
# (src/rotoropt/optimize/ipopt_plugin.hpp), into the build folder beside the program.
add_library(rotoropt_ipopt MODULE plugins/ipopt_plugin.cpp)
target_include_directories(rotoropt_ipopt PRIVATE src)
target_link_libraries(rotoropt_ipopt PRIVATE Eigen3::Eigen PkgConfig::IPOPT)
set_target_properties(rotoropt_ipopt PROPERTIES OUTPUT_NAME rotoropt_ipopt LIBRARY_OUTPUT_DIRECTORY
                                                                         ${CMAKE_BINARY_DIR})
add_dependencies(rotoropt_lib rotoropt_ipopt)

# The version and commit of `rotoropt --version` (cmake/version.cmake), regenerated at every build so
# that a new commit needs no re-run of cmake; the header changes, and main.cpp recompiles, only when the
# commit does. ROTOROPT_COMMIT names the commit of sources built outside git (default: git, else
# "unknown").
set(ROTOROPT_COMMIT "" CACHE STRING "commit of `rotoropt --version` for sources built outside git")
find_package(Git QUIET)
add_custom_target(
  rotoropt_version
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -DOUTPUT=${ROTOROPT_GENERATED}/rotoropt/version.hpp
          -DVERSION=${PROJECT_VERSION} -DCOMMIT=${ROTOROPT_COMMIT} -DGIT=${GIT_EXECUTABLE}
          -P ${CMAKE_SOURCE_DIR}/cmake/version.cmake
  BYPRODUCTS ${ROTOROPT_GENERATED}/rotoropt/version.hpp
  COMMENT "Version header (cmake/version.cmake)")

add_executable(rotoropt app/main.cpp)
target_link_libraries(rotoropt PRIVATE rotoropt_lib CLI11::CLI11)
target_include_directories(rotoropt PRIVATE ${ROTOROPT_GENERATED})
add_dependencies(rotoropt rotoropt_version)

# The Python package `rotoropt` for the system interpreter, into build/python/rotoropt (PYTHONPATH=
# build/python): its pure-Python modules (python/rotoropt/, copied at build time) and its compiled core
# rotoropt._core (python/rotoropt_module.cpp). Not under the sanitizers: the interpreter is not
# instrumented.
if(ROTOROPT_PYTHON AND NOT ROTOROPT_SANITIZE)
  set(PYBIND11_FINDPYTHON ON)
  if(NOT Python_EXECUTABLE)
    set(Python_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(pybind11 2.10 CONFIG REQUIRED)
  pybind11_add_module(rotoropt_python NO_EXTRAS python/rotoropt_module.cpp)
  target_link_libraries(rotoropt_python PRIVATE rotoropt_lib)
  set_target_properties(rotoropt_python PROPERTIES OUTPUT_NAME _core LIBRARY_OUTPUT_DIRECTORY
                                                                       ${CMAKE_BINARY_DIR}/python/rotoropt)
  # The single-file module of earlier builds, build/python/rotoropt.*.so, would sit beside the package.
  file(GLOB ROTOROPT_STALE_MODULE ${CMAKE_BINARY_DIR}/python/rotoropt.*.so)
  if(ROTOROPT_STALE_MODULE)
    file(REMOVE ${ROTOROPT_STALE_MODULE})
  endif()
  file(GLOB_RECURSE ROTOROPT_PY_SOURCES CONFIGURE_DEPENDS RELATIVE ${CMAKE_SOURCE_DIR}/python
       ${CMAKE_SOURCE_DIR}/python/rotoropt/*.py)
  set(ROTOROPT_PY_COPIES)
  foreach(f IN LISTS ROTOROPT_PY_SOURCES)
    add_custom_command(
      OUTPUT ${CMAKE_BINARY_DIR}/python/${f}
      COMMAND ${CMAKE_COMMAND} -E copy_if_different ${CMAKE_SOURCE_DIR}/python/${f} ${CMAKE_BINARY_DIR}/python/${f}
      DEPENDS ${CMAKE_SOURCE_DIR}/python/${f})
    list(APPEND ROTOROPT_PY_COPIES ${CMAKE_BINARY_DIR}/python/${f})
  endforeach()
  add_custom_target(rotoropt_python_sources DEPENDS ${ROTOROPT_PY_COPIES} COMMENT "The package's Python modules")
  add_dependencies(rotoropt_python rotoropt_python_sources)
endif()

# `cmake --install BUILD --prefix P`:
#   P/bin/rotoropt, P/lib/rotoropt/librotoropt_ipopt.so (where the installed program and package look
#     for it, nlp.cpp), nothing that needs LD_LIBRARY_PATH (the library is static, the rest is Debian's);
#   P/lib/librotoropt.a, P/include/rotoropt/..., P/lib/cmake/rotoropt (find_package(rotoropt));
#   P/${ROTOROPT_PYTHON_INSTALL_DIR}/rotoropt, the Python package (Debian's layout for /usr/bin/python3).
set(ROTOROPT_PYTHON_INSTALL_DIR lib/python3/dist-packages
    CACHE STRING "where `cmake --install` puts the Python package, relative to the prefix")
install(TARGETS rotoropt RUNTIME DESTINATION bin)
install(TARGETS rotoropt_ipopt LIBRARY DESTINATION lib/rotoropt)
install(TARGETS rotoropt_lib EXPORT rotoroptTargets ARCHIVE DESTINATION lib)
install(DIRECTORY src/rotoropt DESTINATION include FILES_MATCHING PATTERN "*.hpp")
install(EXPORT rotoroptTargets NAMESPACE rotoropt:: DESTINATION lib/cmake/rotoropt)
include(CMakePackageConfigHelpers)
configure_package_config_file(cmake/rotoroptConfig.cmake.in ${CMAKE_BINARY_DIR}/rotoroptConfig.cmake
                              INSTALL_DESTINATION lib/cmake/rotoropt)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/rotoroptConfigVersion.cmake COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/rotoroptConfig.cmake ${CMAKE_BINARY_DIR}/rotoroptConfigVersion.cmake
        DESTINATION lib/cmake/rotoropt)
if(TARGET rotoropt_python)
  install(TARGETS rotoropt_python LIBRARY DESTINATION ${ROTOROPT_PYTHON_INSTALL_DIR}/rotoropt)
  install(DIRECTORY python/rotoropt DESTINATION ${ROTOROPT_PYTHON_INSTALL_DIR} FILES_MATCHING PATTERN "*.py"
          PATTERN __pycache__ EXCLUDE)
endif()

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()
if(ROTOROPT_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
  # The eigen-solution candidates of issue 11, item 5 (bench_structure.cpp, docs/performance.md), for the
  # record only: LAPACKE over the single-threaded OpenBLAS (no threads to pin), and Spectra (header-only).
  # The library itself does not link them; without the packages those rows are left out.
  pkg_check_modules(LAPACKE IMPORTED_TARGET lapacke)
  pkg_check_modules(OPENBLAS IMPORTED_TARGET openblas)
  if(LAPACKE_FOUND AND OPENBLAS_FOUND)
    # OpenBLAS after LAPACKE, so that OpenBLAS' LAPACK, not the reference liblapack.so.3, serves dsygv*.
    target_link_libraries(rotoropt_bench PRIVATE PkgConfig::LAPACKE PkgConfig::OPENBLAS)
    target_compile_definitions(rotoropt_bench PRIVATE ROTOROPT_BENCH_LAPACKE=1)
  endif()
endif()
if(ROTOROPT_FUZZ)
  add_subdirectory(fuzz)
endif()
