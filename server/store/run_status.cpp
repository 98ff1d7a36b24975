#include "store/run_status.hpp"

#include <ostream>

namespace endoswarm::store {

const char* to_string(RunStatus status) {
  switch (status) {
    case RunStatus::queued:
      return "queued";
    case RunStatus::running:
      return "running";
    case RunStatus::succeeded:
      return "succeeded";
    case RunStatus::failed:
      return "failed";
    case RunStatus::cancelled:
      return "cancelled";
  }
  return "failed";  // not reached: every enumerator is handled above
}

std::optional<RunStatus> parse_run_status(std::string_view text) {
  for (const auto status : all_run_statuses)
    if (text == to_string(status)) return status;
  return std::nullopt;
}

bool is_terminal(RunStatus status) {
  return status == RunStatus::succeeded || status == RunStatus::failed ||
         status == RunStatus::cancelled;
}

RunStatus run_status(RunOutcome outcome) {
  switch (outcome) {
    case RunOutcome::succeeded:
      return RunStatus::succeeded;
    case RunOutcome::failed:
      return RunStatus::failed;
    case RunOutcome::cancelled:
      return RunStatus::cancelled;
  }
  return RunStatus::failed;  // not reached
}

std::ostream& operator<<(std::ostream& out, RunStatus status) {
  return out << to_string(status);
}

}  // namespace endoswarm::store
