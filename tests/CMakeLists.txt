# One GoogleTest executable per module, discovered by CTest; benchmarks under bench/.
# ENDOSWARM_TEST_SUITES names the suites to build (by folder); the tsan preset
# builds only those with threads. A suite whose folder holds no tests is a
# configure error, never a silent drop.
set(ENDOSWARM_TEST_SUITES "core;controller;sim;store;server;cli" CACHE STRING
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

endoswarm_test_suite(core_tests DIR core LIBS endoswarm::core)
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

# Deployment, over the release binary only (not under the sanitizers): the
# shipped Slurm scripts on a real single-node Slurm started for the test
# (label slurm; skipped with the reason when the daemons cannot start), and the
# manifests of `endoswarm plan --k8s-job` against the official Kubernetes
# schemas (label k8s; tests/k8s/node_modules comes from scripts/bootstrap).
if("cli" IN_LIST ENDOSWARM_TEST_SUITES AND NOT ENDOSWARM_SANITIZE)
  add_test(NAME Slurm.ShardedArrayWithKilledTaskResubmittedCollectsToTheSweep
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/slurm/single-node
                   ${CMAKE_CURRENT_SOURCE_DIR}/slurm/sweep-end-to-end $<TARGET_FILE:endoswarm>)
  set_tests_properties(Slurm.ShardedArrayWithKilledTaskResubmittedCollectsToTheSweep PROPERTIES
                       LABELS slurm SKIP_RETURN_CODE 77 TIMEOUT 600)
  add_test(NAME K8s.GeneratedManifestsValidateAgainstTheSchemas
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/k8s/check $<TARGET_FILE:endoswarm>)
  set_tests_properties(K8s.GeneratedManifestsValidateAgainstTheSchemas PROPERTIES
                       LABELS k8s TIMEOUT 120)
endif()

# The contract: the CLI suites that speak HTTP to a real `endoswarm serve` run
# again with their traffic through Stoplight Prism (`prism proxy --errors`,
# tests/contract, installed by scripts/bootstrap), which checks every request
# and response against the served OpenAPI document; any violation fails the
# test (tests/cli/server_process.hpp). Left out, each for its reason: Chaos
# (dozens of server restarts, each a Prism start of seconds; about faults, not
# the document), Abuse (raw bytes, sent to the server's own port anyway) and
# ServeLogs (it counts the server's access lines, and Prism adds its own fetch
# of /api/openapi.json). Requests a test makes invalid on purpose go to the
# server's own port (server_port()), since Prism would answer them itself.
# Only the ci preset (scripts/test) runs them: the sanitizer presets add
# nothing to a contract.
option(ENDOSWARM_CONTRACT_TESTS "Run the HTTP suites again through Prism (tests/contract)" OFF)
if(TARGET cli_tests AND ENDOSWARM_CONTRACT_TESTS)
  set(prism ${PROJECT_SOURCE_DIR}/tests/contract/node_modules/.bin/prism)
  foreach(filter Serve.* Health.* Readme.* Cluster.Import* Cluster.ALargePlan* Db.ABackup* Load.*
                 ServeMetrics.*)
    string(REGEX REPLACE "\\.?\\*$" "" suite "${filter}")
    add_test(NAME contract.${suite} COMMAND cli_tests --gtest_filter=${filter})
    set_tests_properties(contract.${suite} PROPERTIES LABELS contract
      ENVIRONMENT "ENDOSWARM_CONTRACT_PROXY=${prism};SCARF_ANALYTICS=false")
  endforeach()
  add_test(NAME contract.redocly_lint
    COMMAND ${PROJECT_SOURCE_DIR}/tests/contract/node_modules/.bin/redocly lint
            --config ${PROJECT_SOURCE_DIR}/tests/contract/redocly.yaml
            ${PROJECT_SOURCE_DIR}/server/service/openapi.json)
  set_tests_properties(contract.redocly_lint PROPERTIES LABELS contract
    ENVIRONMENT "REDOCLY_TELEMETRY=off;REDOCLY_SUPPRESS_UPDATE_NOTICE=true")
endif()

if(ENDOSWARM_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
