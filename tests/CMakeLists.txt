# One GoogleTest executable per module, discovered by CTest; benchmarks under bench/.
# ENDOSWARM_TEST_SUITES names the suites to build (by folder); the tsan preset
# builds only those with threads. A suite whose folder holds no tests is a
# configure error, never a silent drop.
set(ENDOSWARM_TEST_SUITES "controller;sim;store;server;cli" CACHE STRING
    "Test suites to build, by folder under tests/")

function(endoswarm_test_suite name)
  cmake_parse_arguments(ARG "" "DIR" "LIBS" ${ARGN})
  if(NOT ARG_DIR IN_LIST ENDOSWARM_TEST_SUITES)
    return()
  endif()
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${ARG_DIR}/*.cpp)
  if(NOT sources)
    message(FATAL_ERROR "tests/${ARG_DIR} holds no test sources for ${name}")
  endif()
  add_executable(${name} ${sources})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gmock GTest::gtest_main
                                        endoswarm::options)
  target_compile_definitions(${name} PRIVATE
    ENDOSWARM_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    ENDOSWARM_BINARY_DIR="${PROJECT_BINARY_DIR}")
  endoswarm_build_speed(${name} PCH <gtest/gtest.h> <gmock/gmock.h> <nlohmann/json.hpp> <vector>
                                      <string>)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${ARG_DIR})
endfunction()

endoswarm_test_suite(controller_tests DIR controller LIBS endoswarm::controller Eigen3::Eigen)
# It replaces the global operator new and delete: that must be a translation
# unit of its own, or GCC inlines the replacements into the other tests.
set_source_files_properties(controller/allocation_test.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
endoswarm_test_suite(sim_tests DIR sim LIBS endoswarm::sim)
# The unit tests of the sim's private headers (grid, geometry, json_reader, metrics).
if(TARGET sim_tests)
  target_include_directories(sim_tests PRIVATE ${PROJECT_SOURCE_DIR}/sim/src)
endif()
endoswarm_test_suite(store_tests DIR store LIBS endoswarm::store)
endoswarm_test_suite(service_tests DIR server LIBS endoswarm::service)
# The CLI's processes (spawning `endoswarm`) and its units (parse, http_client);
# SQLite directly, to hold a lock or damage a file as another process would.
endoswarm_test_suite(cli_tests DIR cli LIBS endoswarm_cli SQLite::SQLite3)
if(TARGET cli_tests)
  add_dependencies(cli_tests endoswarm)
  target_compile_definitions(cli_tests PRIVATE ENDOSWARM_EXE="$<TARGET_FILE:endoswarm>")
endif()

if(ENDOSWARM_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
