# endoswarm::core — the headers every module shares: validation problems
# (problems.hpp), the one problem-collecting JSON reader (json_reader.hpp), the
# JSON nesting guard (json_depth.hpp) and the embedded data files
# (embedded.hpp). Header-only, so an INTERFACE target; it lives under
# controller/ because controller/ is the bottom of the dependency chain and the
# top-level folder names are fixed. Tested by tests/core (core_tests).
add_library(endoswarm_core INTERFACE)
add_library(endoswarm::core ALIAS endoswarm_core)
target_include_directories(endoswarm_core INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(endoswarm_core INTERFACE nlohmann_json::nlohmann_json)
