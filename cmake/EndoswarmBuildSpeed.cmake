# How the tree builds fast on a 2-core machine (issue 19; docs/development.md
# has the measurements):
#   - ENDOSWARM_PCH: each target precompiles the heavy third-party headers it
#     uses (Boost.Beast/Asio, nlohmann-json, Eigen, spdlog, CLI11, GoogleTest)
#     once, instead of parsing them again in every translation unit.
#   - ENDOSWARM_UNITY: a unity build, several sources of a target compiled as one
#     translation unit, so nlohmann-json's and Beast's templates are instantiated
#     and optimised once per batch rather than once per file.
#   - ccache, when the machine has it (never required): ENDOSWARM_CCACHE=OFF to
#     leave it out. Paths are made relative to the source tree, so a second clone
#     on the same machine hits the same cache, except for the test suites, whose
#     ENDOSWARM_SOURCE_DIR definition names the clone.
# Both switches are build-time only: what is compiled, and so every result, is
# the same with them on or off (the determinism hash tests run either way).
option(ENDOSWARM_PCH "Precompile heavy third-party headers per target" ON)
option(ENDOSWARM_UNITY "Unity build: compile several sources of a target as one unit" ON)
set(ENDOSWARM_UNITY_BATCH 8 CACHE STRING "Sources per unity translation unit")
option(ENDOSWARM_CCACHE "Use ccache when it is installed" ON)

if(ENDOSWARM_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  find_program(ENDOSWARM_CCACHE_PROGRAM ccache)
  if(ENDOSWARM_CCACHE_PROGRAM)
    # GCC's precompiled headers need these sloppiness flags to be cacheable.
    set(CMAKE_CXX_COMPILER_LAUNCHER
        ${CMAKE_COMMAND} -E env
        "CCACHE_SLOPPINESS=pch_defines,time_macros,include_file_mtime,include_file_ctime"
        "CCACHE_BASEDIR=${PROJECT_SOURCE_DIR}" ${ENDOSWARM_CCACHE_PROGRAM})
    message(STATUS "endoswarm: compiling through ${ENDOSWARM_CCACHE_PROGRAM}")
  endif()
endif()

# endoswarm_build_speed(TARGET [PCH header...])
# Applies the switches above to TARGET: its precompiled headers, and the unity
# build.
function(endoswarm_build_speed target)
  cmake_parse_arguments(ARG "" "" "PCH" ${ARGN})
  if(ENDOSWARM_PCH AND ARG_PCH)
    target_precompile_headers(${target} PRIVATE ${ARG_PCH})
  endif()
  if(ENDOSWARM_UNITY)
    set_target_properties(${target} PROPERTIES UNITY_BUILD ON
                                               UNITY_BUILD_BATCH_SIZE ${ENDOSWARM_UNITY_BATCH})
    # GCC takes every file but the unity file itself for a header, and so warns
    # about any class of a source file whose members use that file's anonymous
    # namespace (a pimpl's Impl, a route handler's state); in a source file that
    # is correct.
    target_compile_options(${target} PRIVATE $<$<CXX_COMPILER_ID:GNU>:-Wno-subobject-linkage>)
  endif()
endfunction()
