// Validation problems shared by every input endoswarm reads: controller
// parameter files, scenario files, experiment requests and CLI flags. Each
// input is validated once, at the edge, and every problem is reported at once.
#pragma once

#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace endoswarm {

/// One thing wrong with an input, located by a JSON path such as
/// "/glands/2/alpha" (RFC 6901 pointer) or a flag name such as "--robots".
struct Problem {
  std::string path;
  std::string message;
  friend bool operator==(const Problem&, const Problem&) = default;
};

/// Thrown when an input has one or more problems; what() lists them all.
class ValidationError : public std::runtime_error {
 public:
  ValidationError(std::string what_input, std::vector<Problem> problems)
      : std::runtime_error(format(what_input, problems)), problems_(std::move(problems)) {}

  const std::vector<Problem>& problems() const noexcept { return problems_; }

 private:
  static std::string format(const std::string& what_input, const std::vector<Problem>& problems) {
    std::string text = what_input + ": " + std::to_string(problems.size()) +
                       (problems.size() == 1 ? " problem" : " problems");
    for (const auto& p : problems) text += "\n  " + p.path + ": " + p.message;
    return text;
  }
  std::vector<Problem> problems_;
};

}  // namespace endoswarm
