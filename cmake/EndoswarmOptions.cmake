# endoswarm::options — the compile options every endoswarm target links.
add_library(endoswarm_options INTERFACE)
add_library(endoswarm::options ALIAS endoswarm_options)

target_compile_options(endoswarm_options INTERFACE
  -Wall -Wextra -Wpedantic
  # Deterministic floating point: no fused multiply-add contraction, so a run's
  # numbers do not depend on which instructions the compiler picked.
  -ffp-contract=off)

if(ENDOSWARM_SANITIZE)
  target_compile_options(endoswarm_options INTERFACE
    -fsanitize=${ENDOSWARM_SANITIZE} -fno-sanitize-recover=all -fno-omit-frame-pointer)
  target_link_options(endoswarm_options INTERFACE -fsanitize=${ENDOSWARM_SANITIZE})
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    # GCC's flow analysis under sanitizers reports uninitialised reads that are
    # not there (std::function inside std::regex at -O1, GCC 12).
    target_compile_options(endoswarm_options INTERFACE -Wno-maybe-uninitialized)
  endif()
  if(ENDOSWARM_SANITIZE MATCHES "thread" AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    # GCC warns that TSan does not model std::atomic_thread_fence, which Asio's
    # std_fenced_block uses; Asio's handler hand-offs also synchronise through
    # mutexes that TSan does see, so the warning (an error under -Werror) is noise.
    target_compile_options(endoswarm_options INTERFACE -Wno-tsan)
  endif()
endif()

# endoswarm_hot_code(TARGET): the simulation's inner loops (controller, sim) are
# compiled at -O1 even in a Debug sanitizer build (the dev preset), where the
# rest stays at -O0: the sanitizer suites then run the simulation about as fast
# as an optimised build would under ASan, while Beast's and nlohmann-json's
# templates in the server and the tests, which take most of the compile time and
# little of the run time, are not optimised (docs/development.md has the times).
function(endoswarm_hot_code target)
  if(ENDOSWARM_SANITIZE AND CMAKE_BUILD_TYPE STREQUAL "Debug")
    target_compile_options(${target} PRIVATE -O1)
  endif()
endfunction()
