// `endoswarm serve`: the REST API, the durable queue and the worker pool.
// SIGINT/SIGTERM stop it gracefully (see Service::shutdown); exit status 0.
#include <pthread.h>
#include <spdlog/sinks/base_sink.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <optional>
#include <thread>

#include "cli/commands.hpp"
#include "cli/http_client.hpp"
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
};

// Standard output through stdio's buffer, flushed only when asked: request
// lines cost no write(2) each (see configure_logging).
class BufferedStdoutSink final : public spdlog::sinks::base_sink<std::mutex> {
 protected:
  void sink_it_(const spdlog::details::log_msg& message) override {
    spdlog::memory_buf_t line;
    formatter_->format(message, line);
    std::fwrite(line.data(), 1, line.size(), stdout);
  }
  void flush_() override { std::fflush(stdout); }
};

void configure_logging() {
  // One line per event: time, level, then key=value pairs. Lifecycle events
  // (the default logger) are flushed line by line. Request lines, thousands a
  // second under load, go through stdio's buffer instead: no write(2) per request,
  // and no hand-off to another thread (on two busy cores an async logger's
  // wake-ups cost as much as the writes). They reach the output within a second,
  // or with the next lifecycle event, in order, since both write to stdout.
  if (spdlog::get(service::request_logger_name)) return;
  auto requests = std::make_shared<spdlog::logger>(service::request_logger_name,
                                                   std::make_shared<BufferedStdoutSink>());
  requests->flush_on(spdlog::level::warn);
  spdlog::register_logger(requests);
  spdlog::flush_every(std::chrono::seconds(1));
  spdlog::set_pattern("%Y-%m-%dT%H:%M:%S.%e%z %l %v");
  if (const char* level = std::getenv("ENDOSWARM_LOG_LEVEL"))
    spdlog::set_level(spdlog::level::from_str(level));
}

int serve(const ServeFlags& flags) {
  configure_logging();
  service::ServiceOptions options;
  options.database_path = flags.db;
  options.workers =
      flags.workers > 0 ? flags.workers : std::max(1, int(std::thread::hardware_concurrency()));
  options.http.bind_address = flags.bind;
  options.http.port = static_cast<unsigned short>(flags.port);
  options.http.threads = flags.http_threads;
  options.http.read_timeout =
      std::chrono::milliseconds(static_cast<long long>(flags.read_timeout_s * 1000));
  options.api.cors_origin = flags.cors_origin;
  // WebSocket origins besides the server's own (the CORS origin is one too).
  options.live.allowed_origins = flags.allow_origins;
  if (!flags.cors_origin.empty()) options.live.allowed_origins.push_back(flags.cors_origin);
  options.grace = std::chrono::milliseconds(static_cast<long long>(flags.grace_s * 1000));
  options.max_crashes = flags.max_crashes;
  options.full_check = flags.check_db;
  options.api.token = token_from(flags.token_file);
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
                      "Send CORS headers allowing this origin (default: none)");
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
  command->callback([flags, &context] { context.exit_code = serve(*flags); });
}

}  // namespace endoswarm::cli
