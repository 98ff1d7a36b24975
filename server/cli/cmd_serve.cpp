// `endoswarm serve`: the REST API, the durable queue and the worker pool.
// SIGINT/SIGTERM stop it gracefully (see Service::shutdown); exit status 0.
#include <pthread.h>
#include <spdlog/spdlog.h>
#include <sys/resource.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <optional>
#include <thread>

#include "cli/commands.hpp"
#include "cli/http_client.hpp"
#include "cli/logging.hpp"
#include "service/service.hpp"

namespace endoswarm::cli {
namespace {

struct ServeFlags {
  std::string bind = "127.0.0.1";
  int port = 8080;
  std::string db = "data/endoswarm.sqlite";
  int workers = 0;
  int http_threads = 2;
  std::string web_root = "web/dist";
  std::string token_file;
  std::string cors_origin;
  std::vector<std::string> allow_origins;
  double grace_s = 10;
  int max_crashes = 3;
  bool check_db = false;
  double read_timeout_s = 30;
  int max_connections = int(service::HttpServerOptions{}.max_connections);
  // Budgets in robot-seconds (robots x duration_s, summed over runs).
  double experiment_budget_robot_s = service::ApiOptions{}.limits.max_robot_seconds;
  double server_budget_robot_s = service::ApiOptions{}.max_server_robot_seconds;
  std::string port_file;
  bool metrics_auth = false;
  LoggingFlags logging;
};

// Room for --max-connections file descriptors besides the database's and the
// logs': the soft limit is raised towards the hard one when it is lower.
void make_room_for_connections(std::size_t connections) {
  constexpr rlim_t others = 64;
  const rlim_t needed = rlim_t(connections) + others;
  rlimit limit{};
  if (getrlimit(RLIMIT_NOFILE, &limit) != 0 || limit.rlim_cur >= needed) return;
  rlimit raised = limit;
  raised.rlim_cur = limit.rlim_max == RLIM_INFINITY ? needed : std::min(needed, limit.rlim_max);
  if (setrlimit(RLIMIT_NOFILE, &raised) == 0) limit = raised;
  if (limit.rlim_cur < needed)
    spdlog::warn(
        "event=fd_limit_low limit={} max_connections={} note=\"connections past about {} will "
        "fail to be accepted; raise ulimit -n or lower --max-connections\"",
        limit.rlim_cur, connections, limit.rlim_cur > others ? limit.rlim_cur - others : 0);
}

int serve(const ServeFlags& flags) {
  configure_serve_logging(flags.logging);
  service::ServiceOptions options;
  options.database_path = flags.db;
  options.workers =
      flags.workers > 0 ? flags.workers : std::max(1, int(std::thread::hardware_concurrency()));
  options.http.bind_address = flags.bind;
  options.http.port = static_cast<unsigned short>(flags.port);
  options.http.threads = flags.http_threads;
  options.http.read_timeout =
      std::chrono::milliseconds(static_cast<long long>(flags.read_timeout_s * 1000));
  options.http.max_connections = std::size_t(flags.max_connections);
  make_room_for_connections(options.http.max_connections);
  options.api.cors_origin = flags.cors_origin;
  // WebSocket origins besides the server's own (the CORS origin is one too).
  options.live.allowed_origins = flags.allow_origins;
  if (!flags.cors_origin.empty()) options.live.allowed_origins.push_back(flags.cors_origin);
  options.grace = std::chrono::milliseconds(static_cast<long long>(flags.grace_s * 1000));
  options.max_crashes = flags.max_crashes;
  options.full_check = flags.check_db;
  options.api.token = token_from(flags.token_file);
  options.api.limits.max_robot_seconds = flags.experiment_budget_robot_s;
  options.api.max_server_robot_seconds = flags.server_budget_robot_s;
  options.metrics_need_token = flags.metrics_auth;
  if (flags.metrics_auth && options.api.token.empty())
    throw UsageError("serve: --metrics-auth needs a token (--token-file or ENDOSWARM_TOKEN)");
  if (!flags.port_file.empty()) {
    const auto parent = std::filesystem::path(flags.port_file).parent_path();
    if (!parent.empty() && !std::filesystem::is_directory(parent))
      throw UsageError("serve: --port-file: the folder " + parent.string() + " does not exist");
    if (std::filesystem::is_directory(flags.port_file))
      throw UsageError("serve: --port-file: " + flags.port_file + " is a folder");
    options.port_file = flags.port_file;
  }
  if (!flags.web_root.empty() && std::filesystem::is_directory(flags.web_root))
    options.api.web_root = flags.web_root;
  else if (!flags.web_root.empty())
    spdlog::warn("event=web_root_missing path={} note=\"the dashboard is not served\"",
                 flags.web_root);
  if (const auto parent = std::filesystem::path(flags.db).parent_path(); !parent.empty())
    std::filesystem::create_directories(parent);

  // Block the stop signals in every thread; this one waits for them.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGINT);
  sigaddset(&stop_signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);

  std::optional<service::Service> service;
  try {
    service.emplace(options);
  } catch (const store::DatabaseRefused& e) {  // in use, foreign, newer or damaged
    throw UsageError(std::string("serve: ") + e.what());  // exit status 2
  }
  service->start();
  int signal_number = 0;
  sigwait(&stop_signals, &signal_number);
  spdlog::info("event=signal_received signal={}", signal_number == SIGINT ? "SIGINT" : "SIGTERM");
  service->shutdown();
  flush_logs();
  return exit_ok;
}

}  // namespace

void add_serve_command(CLI::App& app, Context& context) {
  auto flags = std::make_shared<ServeFlags>();
  auto* command = app.add_subcommand(
      "serve", "Serve the REST API and dashboard, queue experiments and run them on workers");
  command->add_option("--bind", flags->bind, "Address to listen on")->capture_default_str();
  command->add_option("--port", flags->port, "TCP port (0 picks a free one; the log says which)")
      ->check(CLI::Range(0, 65535))
      ->capture_default_str();
  command->add_option("--db", flags->db, "SQLite database file (created and migrated)")
      ->capture_default_str();
  command->add_option("--workers", flags->workers, "Worker threads (default: number of cores)")
      ->check(CLI::Range(1, 1024));
  command->add_option("--http-threads", flags->http_threads, "Network threads")
      ->check(CLI::Range(1, 64))
      ->capture_default_str();
  command->add_option("--web-root", flags->web_root, "Dashboard files to serve at /")
      ->capture_default_str();
  command->add_option("--token-file", flags->token_file,
                      "File holding the bearer token mutating requests need (or ENDOSWARM_TOKEN)");
  command->add_option("--cors-origin", flags->cors_origin,
                      "Let pages of this origin (scheme://host[:port], exactly as browsers send "
                      "it) read the API: CORS headers for requests from it, preflights on the "
                      "API's endpoints (default: none)")
      ->check(CLI::Validator(
          [](const std::string& origin) -> std::string {
            const auto scheme = origin.find("://");
            const bool ok = (origin.starts_with("http://") || origin.starts_with("https://")) &&
                            origin.size() > scheme + 3 &&
                            origin.find_first_of("/?#* \t", scheme + 3) == std::string::npos;
            return ok ? "" : "must be an origin such as http://lab.example:5173 (no path, no *)";
          },
          "ORIGIN"));
  command->add_option("--allow-origin", flags->allow_origins,
                      "Also accept live WebSocket (/ws) connections from this origin (repeatable; "
                      "default: only the server's own)");
  command
      ->add_option("--grace-s", flags->grace_s,
                   "Seconds running runs may take to finish at shutdown before being requeued")
      ->check(CLI::Range(0.0, 3600.0))
      ->capture_default_str();
  command->add_flag("--check-db", flags->check_db,
                    "Check the whole database (PRAGMA integrity_check) before serving; without "
                    "it, start-up runs the quicker quick_check");
  command
      ->add_option("--max-crashes", flags->max_crashes,
                   "A run that was running when the server died this many times is failed at "
                   "the next start instead of being tried again")
      ->check(CLI::Range(1, 1000))
      ->capture_default_str();
  command
      ->add_option("--read-timeout-s", flags->read_timeout_s,
                   "Seconds a client may take to send a whole request (slow or stalled "
                   "connections are closed)")
      ->check(CLI::Range(0.05, 3600.0))
      ->capture_default_str();
  command
      ->add_option("--max-connections", flags->max_connections,
                   "Open connections (HTTP and WebSocket) at most; one more is answered 503 "
                   "with Retry-After and closed")
      ->check(CLI::Range(1, 100000))
      ->capture_default_str();
  // Budgets and fairness (docs/api.md, "Budgets and the fair queue").
  command
      ->add_option("--experiment-budget-robot-s", flags->experiment_budget_robot_s,
                   "Most robot-seconds (robots x runs x duration_s) one experiment may ask for; "
                   "more is refused with 422")
      ->check(CLI::Range(1.0, 1e12))
      ->capture_default_str();
  command
      ->add_option("--server-budget-robot-s", flags->server_budget_robot_s,
                   "Most robot-seconds of queued and running work the server holds; an "
                   "experiment that would exceed it is refused with 422")
      ->check(CLI::Range(1.0, 1e12))
      ->capture_default_str();
  command->add_option("--port-file", flags->port_file,
                      "Write the port listened on to this file (before the listening line; "
                      "removed at shutdown)");
  command->add_flag("--metrics-auth", flags->metrics_auth,
                    "GET /metrics needs the bearer token too (default: open, as reads are)");
  command
      ->add_option("--log-level", flags->logging.level,
                   std::string("Log level: ") + log_level_names +
                       " (default: ENDOSWARM_LOG_LEVEL, else info; access lines are debug)")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "warning", "error", "critical",
                             "off"}));
  command->add_option("--log-format", flags->logging.format,
                      "text (time level key=value...) or json (one object per line)")
      ->check(CLI::IsMember({"text", "json"}))
      ->capture_default_str();
  command->add_option("--access-log", flags->logging.access_log,
                      "Write one line per HTTP request to this file, rotated by size (default: "
                      "access lines only at --log-level debug, on standard output)");
  command
      ->add_option("--access-log-max-bytes", flags->logging.access_log_max_bytes,
                   "Rotate the access log when it would grow past this many bytes")
      ->check(CLI::Range(std::size_t{4096}, std::size_t{1} << 40))
      ->capture_default_str();
  command
      ->add_option("--access-log-files", flags->logging.access_log_files,
                   "Rotated access log files kept besides FILE (access.1.log ... for access.log)")
      ->check(CLI::Range(std::size_t{1}, std::size_t{100}))
      ->capture_default_str();
  command->callback([flags, &context] { context.exit_code = serve(*flags); });
}

}  // namespace endoswarm::cli
