# libFuzzer targets (the fuzz preset: clang, ASan + UBSan). The libraries are
# built with -fsanitize=fuzzer-no-link (coverage), the targets link the fuzzer's
# main. Run them with scripts/fuzz; seed corpora live in corpus/<target>/.
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "ENDOSWARM_BUILD_FUZZERS needs clang (use the fuzz preset)")
endif()

function(endoswarm_fuzzer name)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  add_executable(fuzz_${name} ${name}_fuzz.cpp)
  target_link_libraries(fuzz_${name} PRIVATE ${ARG_LIBS} endoswarm::options)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  set_target_properties(fuzz_${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz)
endfunction()

endoswarm_fuzzer(experiment LIBS endoswarm::sim)
endoswarm_fuzzer(scenario LIBS endoswarm::sim)
endoswarm_fuzzer(params LIBS endoswarm::controller)
endoswarm_fuzzer(http LIBS endoswarm::service)
endoswarm_fuzzer(ws_message LIBS endoswarm::service)
