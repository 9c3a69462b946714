file(GLOB ROTOROPT_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
add_executable(rotoropt_bench ${ROTOROPT_BENCH_SOURCES})
target_link_libraries(rotoropt_bench PRIVATE rotoropt_lib benchmark::benchmark benchmark::benchmark_main)
target_compile_definitions(rotoropt_bench PRIVATE ROTOROPT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
