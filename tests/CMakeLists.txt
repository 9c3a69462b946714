find_package(GTest REQUIRED)
file(GLOB ROTOROPT_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
add_executable(rotoropt_tests ${ROTOROPT_TEST_SOURCES})
# SQLite directly too: test_recorder.cpp makes foreign SQLite databases to reject.
target_link_libraries(rotoropt_tests PRIVATE rotoropt_lib GTest::gtest GTest::gtest_main SQLite::SQLite3)
target_include_directories(rotoropt_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(rotoropt_tests PRIVATE ROTOROPT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                                  ROTOROPT_CLI="$<TARGET_FILE:rotoropt>")
add_dependencies(rotoropt_tests rotoropt)
include(GoogleTest)
gtest_discover_tests(rotoropt_tests DISCOVERY_TIMEOUT 60)
