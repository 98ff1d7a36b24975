// Logging of `endoswarm serve` (docs/operations.md, "Logs"): lifecycle events
// (`event=... key=value`) at info on standard output, as text or one JSON object
// per line; access lines at debug, or always into a size-rotated file with
// --access-log; the listening line at every level.
#pragma once

#include <cstddef>
#include <memory>
#include <optional>
#include <string>

namespace spdlog {
class formatter;
}

namespace endoswarm::cli {

struct LoggingFlags {
  /// trace, debug, info, warn, error, critical or off; empty: ENDOSWARM_LOG_LEVEL, else info.
  std::string level;
  /// "text" (time level key=value...) or "json" (one object per line).
  std::string format = "text";
  /// Access lines go here (at every level) instead of standard output (at debug).
  std::string access_log;
  /// An access log file is rotated when it would grow past this many bytes...
  std::size_t access_log_max_bytes = 10 * 1024 * 1024;
  /// ...keeping this many rotated files besides FILE (access.1.log ... for access.log).
  std::size_t access_log_files = 5;
};

/// The log level names accepted by --log-level and ENDOSWARM_LOG_LEVEL.
inline constexpr const char* log_level_names = "trace, debug, info, warn, error, critical, off";

/// Sets up the default (lifecycle) logger, the access logger and the announce
/// logger. Throws UsageError for a bad level or an access log that cannot be opened.
void configure_serve_logging(const LoggingFlags& flags);

/// Writes everything buffered (before exit).
void flush_logs();

/// The JSON-lines formatter of --log-format json: {"time","level", then the
/// message's key=value pairs as fields (numbers as numbers), or "msg"}.
std::unique_ptr<spdlog::formatter> make_json_formatter();

}  // namespace endoswarm::cli
