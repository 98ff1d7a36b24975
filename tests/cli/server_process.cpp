#include "cli/server_process.hpp"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <cerrno>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <regex>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include "cli/run_process.hpp"

extern char** environ;

namespace endoswarm::test {

namespace beast = boost::beast;
namespace http = beast::http;
namespace net = boost::asio;

HttpReply http_request(unsigned short port, const std::string& method, const std::string& target,
                       const std::string& body, const std::string& content_type,
                       const std::string& authorization) {
  net::io_context io;
  beast::tcp_stream stream(io);
  stream.expires_after(std::chrono::seconds(60));
  stream.connect(net::ip::tcp::endpoint(net::ip::make_address("127.0.0.1"), port));
  http::request<http::string_body> request(http::string_to_verb(method), target, 11);
  request.set(http::field::host, "127.0.0.1:" + std::to_string(port));
  if (!body.empty() || method == "POST") {
    request.body() = body;
    if (!content_type.empty()) request.set(http::field::content_type, content_type);
  }
  if (!authorization.empty()) request.set(http::field::authorization, authorization);
  request.prepare_payload();
  http::write(stream, request);
  beast::flat_buffer buffer;
  http::response_parser<http::string_body> parser;
  parser.body_limit(1ull << 30);
  http::read(stream, buffer, parser);
  const auto& response = parser.get();
  // Prism (the contract proxy) names what it found wrong in this header.
  if (const auto violations = response.find("sl-violations"); violations != response.end())
    ADD_FAILURE() << "the OpenAPI contract is violated by " << method << " " << target << ": "
                  << violations->value();
  beast::error_code ignored;
  stream.socket().shutdown(net::ip::tcp::socket::shutdown_both, ignored);
  return {static_cast<int>(response.result_int()), response.body(),
          std::string(response[http::field::content_type]),
          std::string(response[http::field::location])};
}

namespace {
// Starts argv with stdout and stderr appended to log_path and stdin /dev/null;
// its pid (defined below).
int spawn_logged(std::vector<std::string> argv, const std::string& log_path);
}  // namespace

ServerProcess::ServerProcess(const std::vector<std::string>& arguments, std::string log_path,
                             std::chrono::seconds startup_deadline)
    : log_path_(std::move(log_path)) {
  std::vector<std::string> argv = {ENDOSWARM_EXE, "serve", "--bind", "127.0.0.1", "--port", "0"};
  argv.insert(argv.end(), arguments.begin(), arguments.end());
  pid_ = spawn_logged(std::move(argv), log_path_);

  // The start-up line says which port the kernel picked (as text or, with
  // --log-format json, as a JSON object).
  const std::regex listening(R"((?:event=listening .*port=|"event":"listening".*"port":)(\d+))");
  const bool started = eventually(
      [&] {
        std::smatch match;
        const auto text = log();
        if (std::regex_search(text, match, listening)) {
          port_ = static_cast<unsigned short>(std::stoi(match[1]));
          return true;
        }
        int status = 0;
        if (waitpid(pid_, &status, WNOHANG) == pid_) {
          pid_ = -1;
          throw std::runtime_error("endoswarm serve exited at start-up:\n" + log());
        }
        return false;
      },
      startup_deadline);
  if (!started) throw std::runtime_error("endoswarm serve did not start:\n" + log());
  if (const char* prism = std::getenv("ENDOSWARM_CONTRACT_PROXY")) prism_ = prism;
}

unsigned short ServerProcess::port() const {
  if (prism_.empty()) return port_;
  std::call_once(proxy_started_, [this] { start_proxy(); });
  return proxy_port_;
}

namespace {
int spawn_logged(std::vector<std::string> argv, const std::string& log_path) {
  std::vector<char*> args;
  for (auto& a : argv) args.push_back(a.data());
  args.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log_path.c_str(), O_WRONLY | O_CREAT | O_APPEND,
                                   0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  int pid = -1;
  const int rc = posix_spawn(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) throw std::system_error(rc, std::generic_category(), "posix_spawn " + argv[0]);
  return pid;
}

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}
}  // namespace

void ServerProcess::start_proxy() const {
  // The document as served, so that what is checked is what clients read.
  const auto upstream = "http://127.0.0.1:" + std::to_string(port_);
  const auto prism_log = log_path_ + ".prism";
  proxy_pid_ = spawn_logged({prism_, "proxy", upstream + "/api/openapi.json", upstream, "--errors",
                             "--cors", "false", "--host", "127.0.0.1", "--port", "0"},
                            prism_log);
  const std::regex listening(R"(Prism is listening on http://127\.0\.0\.1:(\d+))");
  const bool started = eventually(
      [&] {
        std::smatch match;
        const auto text = read_text(prism_log);
        if (std::regex_search(text, match, listening)) {
          proxy_port_ = static_cast<unsigned short>(std::stoi(match[1]));
          return true;
        }
        int status = 0;
        if (waitpid(proxy_pid_, &status, WNOHANG) == proxy_pid_) {
          proxy_pid_ = -1;
          throw std::runtime_error("prism exited at start-up:\n" + text);
        }
        return false;
      },
      std::chrono::seconds(120));
  if (!started) throw std::runtime_error("prism did not start:\n" + read_text(prism_log));
}

void ServerProcess::check_proxy_log() const {
  // Prism logs a checked exchange's findings as "Violation: ...", and a
  // request it answered itself — not valid by the document (422, 401), no such
  // path or method (404, 405), an answer that violates it (500 VIOLATIONS) —
  // with one of its own problem types. (A server that is down, as some tests
  // want it, is a FetchError: not the document's business.)
  std::istringstream lines(read_text(log_path_ + ".prism"));
  for (std::string line; std::getline(lines, line);)
    if (line.find("Violation:") != std::string::npos ||
        line.find("Request terminated with error: https://stoplight.io/prism/errors#") !=
            std::string::npos)
      ADD_FAILURE() << "Prism (the OpenAPI contract proxy): " << line;
}

ServerProcess::~ServerProcess() {
  if (proxy_pid_ > 0) {
    kill(proxy_pid_, SIGKILL);
    int status = 0;
    waitpid(proxy_pid_, &status, 0);
    check_proxy_log();
  }
  if (pid_ > 0) {
    kill(pid_, SIGKILL);
    int status = 0;
    waitpid(pid_, &status, 0);
  }
}

void ServerProcess::signal(int signal_number) {
  if (pid_ > 0) kill(pid_, signal_number);
}

std::optional<int> ServerProcess::wait(std::chrono::milliseconds deadline) {
  if (pid_ <= 0) return std::nullopt;
  int status = 0;
  std::optional<int> exit_status;
  eventually(
      [&] {
        if (waitpid(pid_, &status, WNOHANG) != pid_) return false;
        exit_status = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
        return true;
      },
      deadline);
  if (exit_status) pid_ = -1;
  return exit_status;
}

std::string ServerProcess::log() const {
  std::ifstream in(log_path_, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

bool finished(const std::string& status) {
  return status == "succeeded" || status == "failed" || status == "cancelled";
}

nlohmann::json wait_for_experiment(const ServerProcess& server, std::int64_t id,
                                   std::chrono::milliseconds deadline) {
  nlohmann::json experiment;
  const bool done = eventually(
      [&] {
        experiment = server.get("/api/experiments/" + std::to_string(id)).json();
        return finished(experiment["status"].get<std::string>());
      },
      deadline);
  EXPECT_TRUE(done) << experiment.dump();
  return experiment;
}

std::string sqlite_integrity(const std::string& db) {
  const auto result = run_process({"/usr/bin/sqlite3", db, "PRAGMA integrity_check;"});
  return result.status == 0 ? result.out : "sqlite3 failed: " + result.err;
}

}  // namespace endoswarm::test
