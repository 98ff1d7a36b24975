# Google Benchmark programs; build them in the release preset and run them by hand:
#   build/release/tests/bench/bench_controller
# `ctest -L bench` runs each once, as scripts/test does.
find_package(benchmark REQUIRED)
function(endoswarm_benchmark name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  foreach(s IN LISTS ARG_SOURCES)
    if(NOT EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${s})
      message(FATAL_ERROR "benchmark ${name}: tests/bench/${s} is missing")
    endif()
  endforeach()
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} benchmark::benchmark endoswarm::options)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  # Each benchmark also runs once under CTest (label `bench`), with the least
  # time Google Benchmark allows, so that CI sees it execute; alone, so that its
  # load does not disturb the tests that measure time. The figures come from
  # runs by hand (docs/development.md).
  add_test(NAME bench.${name} COMMAND ${name} --benchmark_min_time=0.001)
  set_tests_properties(bench.${name} PROPERTIES LABELS bench RUN_SERIAL ON)
endfunction()

endoswarm_benchmark(bench_controller SOURCES controller_bench.cpp LIBS endoswarm::controller)
endoswarm_benchmark(bench_sim SOURCES sim_bench.cpp LIBS endoswarm::sim)
if(TARGET endoswarm_service)
  endoswarm_benchmark(bench_server SOURCES server_bench.cpp LIBS endoswarm::service)
  endoswarm_benchmark(bench_live SOURCES live_bench.cpp LIBS endoswarm::service)
  endoswarm_benchmark(bench_metrics SOURCES metrics_bench.cpp LIBS endoswarm::service)
endif()
if(TARGET endoswarm_service)
  # Not a Google Benchmark: the WebSocket viewers of tests/bench/soak, by hand.
  add_executable(soak_viewers soak_viewers.cpp)
  target_link_libraries(soak_viewers PRIVATE endoswarm::service endoswarm::options)
  target_include_directories(soak_viewers PRIVATE ${PROJECT_SOURCE_DIR}/tests)
endif()
