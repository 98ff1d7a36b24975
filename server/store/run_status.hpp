// The status of a run, and of an experiment (which takes the same five values
// from its runs): one enum, and its text as the database stores it and the
// API shows it. SQL statements keep the text in their literals.
#pragma once

#include <array>
#include <iosfwd>
#include <optional>
#include <string_view>

namespace endoswarm::store {

enum class RunStatus { queued, running, succeeded, failed, cancelled };

/// An experiment's status: queued until one of its runs starts, running while
/// any run is queued or running, then failed if a run failed, cancelled if a
/// run was cancelled, otherwise succeeded (Store::update_experiment_status).
using ExperimentStatus = RunStatus;

/// Every status, in the order the API documents them.
inline constexpr std::array<RunStatus, 5> all_run_statuses = {
    RunStatus::queued, RunStatus::running, RunStatus::succeeded, RunStatus::failed,
    RunStatus::cancelled};

/// How a run ended: the statuses a run finishes with.
enum class RunOutcome { succeeded, failed, cancelled };
/// The status a run that ended so is stored with.
RunStatus run_status(RunOutcome outcome);

/// "queued", "running", "succeeded", "failed" or "cancelled" (a literal).
const char* to_string(RunStatus status);
/// The status `text` names exactly; nullopt for any other text.
std::optional<RunStatus> parse_run_status(std::string_view text);
/// Succeeded, failed or cancelled: nothing changes it any more.
bool is_terminal(RunStatus status);
/// Writes to_string(status) (test messages, logs).
std::ostream& operator<<(std::ostream& out, RunStatus status);

}  // namespace endoswarm::store
