// The log flags of `endoswarm serve` on a real child process with real files:
// access lines only at debug or in --access-log's size-rotated files (a bounded
// number of them), lifecycle events at info, --log-format json (one object per
// line), the listening line at every level, --port-file, and clear exit-2 errors.
#include <gtest/gtest.h>
#include <signal.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli/run_process.hpp"
#include "cli/server_process.hpp"
#include "store/temp_dir.hpp"

namespace endoswarm::test {
namespace {

using namespace std::chrono_literals;

std::vector<std::string> log_lines(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) lines.push_back(line);
  return lines;
}

std::string file_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

int occurrences(const std::string& text, const std::string& what) {
  int n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

// Stops the server with SIGTERM and expects a clean exit (logs flushed).
void stop_cleanly(ServerProcess& server) {
  server.signal(SIGTERM);
  ASSERT_EQ(server.wait(30s), 0) << server.log();
}

TEST(ServeLogs, AtInfoAccessLinesAreOffAndLifecycleEventsOn) {
  TempDir dir;
  ServerProcess server({"--db", dir.file("db.sqlite"), "--workers", "1"}, dir.file("log"));
  for (int i = 0; i < 20; ++i) ASSERT_EQ(server.get("/api/health").status, 200);
  stop_cleanly(server);
  const auto log = server.log();
  EXPECT_EQ(occurrences(log, "event=request"), 0) << log;
  EXPECT_EQ(occurrences(log, "event=listening"), 1);
  EXPECT_EQ(occurrences(log, "event=shutdown_done"), 1);
}

TEST(ServeLogs, AtDebugAccessLinesGoToStandardOutput) {
  TempDir dir;
  ServerProcess server({"--db", dir.file("db.sqlite"), "--workers", "1", "--log-level", "debug"},
                       dir.file("log"));
  for (int i = 0; i < 20; ++i) ASSERT_EQ(server.get("/api/health").status, 200);
  stop_cleanly(server);
  EXPECT_EQ(occurrences(server.log(), "event=request method=GET path=/api/health status=200"), 20);
}

TEST(ServeLogs, TheListeningLineIsPrintedAtEveryLevel) {
  for (const std::string level : {"warn", "error", "off"}) {
    TempDir dir;
    // ServerProcess waits for the listening line: it starts only if the line is there.
    // No dashboard: its missing folder would be a warning line.
    ServerProcess server(
        {"--db", dir.file("db.sqlite"), "--workers", "1", "--log-level", level, "--web-root", ""},
        dir.file("log"));
    ASSERT_EQ(server.get("/api/health").status, 200);
    stop_cleanly(server);
    const auto log = server.log();
    EXPECT_EQ(occurrences(log, "event=listening"), 1) << level;
    EXPECT_EQ(occurrences(log, "event=shutdown_done"), 0) << level << ": an info line at " << level;
    EXPECT_EQ(log_lines(log).size(), 1u) << log;
  }
}

TEST(ServeLogs, AccessLogIsRotatedBySizeKeepingABoundedNumberOfFiles) {
  TempDir dir;
  const auto access = dir.file("access.log");
  ServerProcess server({"--db", dir.file("db.sqlite"), "--workers", "1", "--access-log", access,
                        "--access-log-max-bytes", "4096", "--access-log-files", "2"},
                       dir.file("log"));
  // About 100 bytes a line: 300 requests make about 30 kB, over 7 files' worth.
  constexpr int requests = 300;
  for (int i = 0; i < requests; ++i)
    ASSERT_EQ(server.get("/api/scenarios/nosuch" + std::to_string(i)).status, 404);
  stop_cleanly(server);
  EXPECT_EQ(occurrences(server.log(), "event=request"), 0) << "access lines stay out of stdout";
  // FILE, FILE.1 and FILE.2; no FILE.3: the oldest lines were dropped.
  ASSERT_TRUE(std::filesystem::exists(access));
  ASSERT_TRUE(std::filesystem::exists(dir.file("access.1.log")));
  ASSERT_TRUE(std::filesystem::exists(dir.file("access.2.log")));
  EXPECT_FALSE(std::filesystem::exists(dir.file("access.3.log")));
  int lines = 0;
  for (const auto& file : {access, dir.file("access.1.log"), dir.file("access.2.log")}) {
    EXPECT_LE(std::filesystem::file_size(file), 4096u) << file;
    const auto text = file_text(file);
    for (const auto& line : log_lines(text)) {
      EXPECT_NE(line.find(" event=request method=GET path=/api/scenarios/nosuch"),
                std::string::npos)
          << line;
      ++lines;
    }
  }
  EXPECT_GT(lines, 60);
  EXPECT_LT(lines, requests);
  // The newest line is in FILE itself.
  EXPECT_NE(file_text(access).find("path=/api/scenarios/nosuch" + std::to_string(requests - 1) +
                                   " status=404"),
            std::string::npos);
}

TEST(ServeLogs, JsonFormatWritesOneObjectPerLine) {
  TempDir dir;
  const auto access = dir.file("access.log");
  ServerProcess server({"--db", dir.file("db.sqlite"), "--workers", "1", "--log-format", "json",
                        "--access-log", access},
                       dir.file("log"));
  ASSERT_EQ(server.get("/api/health").status, 200);
  stop_cleanly(server);
  const auto lines = log_lines(server.log());
  ASSERT_GE(lines.size(), 3u);
  bool listening = false;
  for (const auto& line : lines) {
    const auto object = nlohmann::json::parse(line, nullptr, false);
    ASSERT_TRUE(object.is_object()) << line;
    EXPECT_TRUE(object["time"].is_string()) << line;
    EXPECT_TRUE(object["level"].is_string()) << line;
    ASSERT_TRUE(object.contains("event") || object.contains("msg")) << line;
    if (object.value("event", "") == "listening") {
      listening = true;
      EXPECT_EQ(object["level"], "info");
      EXPECT_EQ(object["port"], server.port()) << "a number, not a string";
      EXPECT_EQ(object["address"], "127.0.0.1");
      EXPECT_EQ(object["auth"], "off");
    }
  }
  EXPECT_TRUE(listening);
  const auto access_lines = log_lines(file_text(access));
  ASSERT_EQ(access_lines.size(), 1u);
  const auto request = nlohmann::json::parse(access_lines[0]);
  EXPECT_EQ(request["event"], "request");
  EXPECT_EQ(request["method"], "GET");
  EXPECT_EQ(request["path"], "/api/health");
  EXPECT_EQ(request["status"], 200);
  EXPECT_TRUE(request["ms"].is_number());
  EXPECT_EQ(request["level"], "debug");
}

TEST(ServeLogs, PortFileHoldsThePortAndIsRemovedAtShutdown) {
  TempDir dir;
  const auto port_file = dir.file("port");
  ServerProcess server({"--db", dir.file("db.sqlite"), "--workers", "1", "--port-file", port_file,
                        "--log-level", "off"},
                       dir.file("log"));
  // Written before the listening line, which ServerProcess waited for.
  EXPECT_EQ(file_text(port_file), std::to_string(server.port()) + "\n");
  EXPECT_FALSE(std::filesystem::exists(port_file + ".tmp"));
  stop_cleanly(server);
  EXPECT_FALSE(std::filesystem::exists(port_file));
}

TEST(ServeLogs, BadLoggingFlagsExitTwoWithAClearMessage) {
  TempDir dir;
  const auto db = dir.file("db.sqlite");
  struct Case {
    std::vector<std::string> args;
    std::string message;
  };
  const std::vector<Case> cases = {
      {{"--log-level", "loud"}, "--log-level"},
      {{"--log-format", "xml"}, "--log-format"},
      {{"--access-log", dir.file("missing/access.log")}, "--access-log: the folder"},
      {{"--access-log", dir.file("")}, "--access-log"},
      {{"--access-log", "a.log", "--access-log-max-bytes", "10"}, "--access-log-max-bytes"},
      {{"--access-log", "a.log", "--access-log-files", "0"}, "--access-log-files"},
      {{"--port-file", dir.file("missing/port")}, "--port-file: the folder"},
      {{"--metrics-auth"}, "--metrics-auth needs a token"},
  };
  for (const auto& [args, message] : cases) {
    std::vector<std::string> argv = {ENDOSWARM_EXE, "serve", "--port", "0", "--db", db};
    argv.insert(argv.end(), args.begin(), args.end());
    const auto result = run_process(argv);
    EXPECT_EQ(result.status, 2) << args[0] << ": " << result.err;
    EXPECT_NE(result.err.find(message), std::string::npos) << result.err;
  }
  // The environment variable is checked as strictly as the flag.
  const auto env = run_process({"/usr/bin/env", "ENDOSWARM_LOG_LEVEL=loud", ENDOSWARM_EXE, "serve",
                                "--port", "0", "--db", db});
  EXPECT_EQ(env.status, 2) << env.err;
  EXPECT_NE(env.err.find("ENDOSWARM_LOG_LEVEL 'loud' is not a log level"), std::string::npos)
      << env.err;
}

}  // namespace
}  // namespace endoswarm::test
