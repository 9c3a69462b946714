# libFuzzer target for the case loader and the modes stage (opt-in: -DROTOROPT_FUZZ=ON, clang only).
# The library is compiled again here with coverage instrumentation and ASan/UBSan, so that the
# normal build is untouched. scripts/ci_fuzz.sh builds and runs it.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "ROTOROPT_FUZZ needs clang (configure with CXX=clang++)")
endif()

# -g1 (line tables): enough for the sanitizers' stack traces, and much quicker to compile than -g.
set(ROTOROPT_FUZZ_FLAGS -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                        -fno-omit-frame-pointer -g1)
# The target reaches the loader and the modes stage only: the sensitivity stage (the slowest files to
# compile, its dual-number templates), the optimizer layer, the recorder, the report and the other
# commands are left out of the instrumented library.
set(ROTOROPT_FUZZ_SOURCES ${ROTOROPT_SOURCES})
list(FILTER ROTOROPT_FUZZ_SOURCES EXCLUDE REGEX
     "/src/rotoropt/(sensitivity/|optimize/|recorder/|report/|commands/(sensitivity|optimize|report)_command)")
add_library(rotoropt_fuzz_lib STATIC ${ROTOROPT_FUZZ_SOURCES})
target_include_directories(rotoropt_fuzz_lib PUBLIC ${PROJECT_SOURCE_DIR}/src)
target_compile_options(rotoropt_fuzz_lib PRIVATE ${ROTOROPT_FUZZ_FLAGS})
target_link_libraries(rotoropt_fuzz_lib PUBLIC Eigen3::Eigen fmt::fmt nlohmann_json::nlohmann_json
                                        PRIVATE tomlplusplus::tomlplusplus)

add_executable(fuzz_case fuzz_case.cpp)
target_compile_options(fuzz_case PRIVATE ${ROTOROPT_FUZZ_FLAGS})
target_link_libraries(fuzz_case PRIVATE rotoropt_fuzz_lib)
target_link_options(fuzz_case PRIVATE -fsanitize=fuzzer,address,undefined)
