// A long-running `endoswarm serve` child for integration tests: started on an
// ephemeral loopback port (read from its start-up log line), spoken to with a
// small blocking HTTP client, stopped by a signal of the test's choosing.
//
// With ENDOSWARM_CONTRACT_PROXY naming Stoplight Prism's executable (CTest's
// contract.* tests set it), a `prism proxy --errors` child stands between the
// test and the server, validating every request and response against the
// OpenAPI document the server serves: port() is then Prism's, and any
// violation Prism reports fails the test (docs/api.md, "The contract in CI").
#pragma once

#include <chrono>
#include <ctime>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace endoswarm::test {

struct HttpReply {
  int status = 0;
  std::string body;
  std::string content_type;
  std::string location;
  nlohmann::json json() const { return nlohmann::json::parse(body); }
};

/// One request on a fresh loopback connection; throws on connection failure.
HttpReply http_request(unsigned short port, const std::string& method, const std::string& target,
                       const std::string& body = "",
                       const std::string& content_type = "application/json",
                       const std::string& authorization = "");

class ServerProcess {
 public:
  /// Starts `endoswarm serve --port 0 --bind 127.0.0.1 <arguments>` with its
  /// output going to `log_path`, and waits (bounded) for its listening line.
  ServerProcess(const std::vector<std::string>& arguments, std::string log_path,
                std::chrono::seconds startup_deadline = std::chrono::seconds(60));
  /// Kills the child (SIGKILL) if it still runs.
  ~ServerProcess();
  ServerProcess(const ServerProcess&) = delete;
  ServerProcess& operator=(const ServerProcess&) = delete;

  /// Where to send HTTP requests: Prism's port when proxied (Prism starts at
  /// the first call: a test of raw bytes only never waits for it), else the
  /// server's.
  unsigned short port() const;
  /// The server's own port, for raw bytes no proxy should rewrite (malformed,
  /// oversized or trickled requests).
  unsigned short server_port() const { return port_; }
  int pid() const { return pid_; }
  /// Sends `signal_number` to the child.
  void signal(int signal_number);
  /// Waits for the child to exit (bounded); its exit status, 128 + signal, or
  /// nullopt when it has not exited by the deadline.
  std::optional<int> wait(std::chrono::milliseconds deadline);
  /// Everything the child logged so far.
  std::string log() const;

  HttpReply get(const std::string& target) const { return http_request(port(), "GET", target); }
  HttpReply post(const std::string& target, const nlohmann::json& body) const {
    return http_request(port(), "POST", target, body.dump());
  }

 private:
  int pid_ = -1;
  void start_proxy() const;
  /// Fails the test for each violation or refusal in Prism's log.
  void check_proxy_log() const;

  std::string log_path_;
  unsigned short port_ = 0;
  // Prism's executable (ENDOSWARM_CONTRACT_PROXY), empty without the proxy.
  std::string prism_;
  mutable std::once_flag proxy_started_;  // tests call port() from many threads
  mutable int proxy_pid_ = -1;
  mutable unsigned short proxy_port_ = 0;
};

/// True for the statuses an experiment or a run ends in.
bool finished(const std::string& status);

/// Polls the experiment until it has finished (a failed expectation when the
/// deadline passes first); its final JSON.
nlohmann::json wait_for_experiment(const ServerProcess& server, std::int64_t id,
                                   std::chrono::milliseconds deadline = std::chrono::seconds(180));

/// `PRAGMA integrity_check` of `db` by the sqlite3 shell: "ok\n" for a sound file.
std::string sqlite_integrity(const std::string& db);

/// Polls `done` with short waits until it holds or `deadline` passes.
template <class Predicate>
bool eventually(Predicate done, std::chrono::milliseconds deadline) {
  const auto end = std::chrono::steady_clock::now() + deadline;
  while (!done()) {
    if (std::chrono::steady_clock::now() > end) return false;
    struct timespec pause {
      0, 20'000'000
    };
    nanosleep(&pause, nullptr);
  }
  return true;
}

}  // namespace endoswarm::test
