// Runs a child process with arguments (no shell), captures stdout and stderr,
// and returns its exit status: the CLI tests' one way to call `endoswarm`.
#pragma once

#include <string>
#include <vector>

namespace endoswarm::test {

struct ProcessResult {
  int status = -1;  // exit status, or 128 + signal number
  std::string out;
  std::string err;
  long peak_rss_kb = 0;  // the child's peak resident memory (ru_maxrss), KiB
};

/// `stdin_text` is written to the child's standard input, which is then closed.
ProcessResult run_process(const std::vector<std::string>& argv, const std::string& stdin_text = {});

#ifdef ENDOSWARM_EXE
/// `endoswarm ARGS...`: the executable under test.
inline ProcessResult endoswarm(std::vector<std::string> args) {
  args.insert(args.begin(), ENDOSWARM_EXE);
  return run_process(args);
}
#endif

}  // namespace endoswarm::test
