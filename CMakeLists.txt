cmake_minimum_required(VERSION 3.25)
project(endoswarm VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Neural-endocrine swarm foraging experiments as a service")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(ENDOSWARM_BUILD_TESTS "Build the GoogleTest suites" ON)
option(ENDOSWARM_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(ENDOSWARM_BUILD_FUZZERS "Build the libFuzzer targets in tests/fuzz (clang; the fuzz preset)" OFF)
set(ENDOSWARM_SANITIZE "" CACHE STRING "Sanitizers: empty, 'address,undefined' or 'thread'")

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(EndoswarmOptions)
include(EndoswarmEmbed)
include(EndoswarmBuildSpeed)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(box2d 2.4 REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(Boost 1.81 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(prometheus-cpp REQUIRED COMPONENTS core)  # Debian ships no version file
find_package(Threads REQUIRED)

add_subdirectory(controller)
add_subdirectory(sim)
add_subdirectory(server)

if(ENDOSWARM_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()
if(ENDOSWARM_BUILD_FUZZERS)
  add_subdirectory(tests/fuzz)
endif()
