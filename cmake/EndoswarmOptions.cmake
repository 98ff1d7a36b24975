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
  if(ENDOSWARM_SANITIZE MATCHES "thread" AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    # GCC warns that TSan does not model std::atomic_thread_fence, which Asio's
    # std_fenced_block uses; Asio's handler hand-offs also synchronise through
    # mutexes that TSan does see, so the warning (an error under -Werror) is noise.
    target_compile_options(endoswarm_options INTERFACE -Wno-tsan)
  endif()
endif()
