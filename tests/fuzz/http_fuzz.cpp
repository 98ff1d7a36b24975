// Fuzzes the HTTP request path: the bytes are what a client sent on one
// connection, parsed by Beast's request parser with the server's limits, and
// every complete request is answered by Api::handle — the function the HTTP
// server calls — over a real SQLite store and a static-file root. Invariants:
// handle() never throws, every answer has a valid status and is not a 500
// (an unexpected exception), and no successful answer carries the file that sits
// next to (outside) the web root; a request the parser refuses gets the
// server's 4xx/5xx problem (refused_request_response), one with a transfer
// coding other than chunked a 501. The malformed-<status>-*.txt seeds are the
// raw requests of issue 22 point 8 (tests/server/http_server_test.cpp sends each
// to a real server).
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <boost/beast/core/buffers_prefix.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket/rfc6455.hpp>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <string_view>

#include "service/api.hpp"
#include "service/http_server.hpp"
#include "service/worker_pool.hpp"
#include "store/store.hpp"

namespace {
namespace fs = std::filesystem;
namespace http = boost::beast::http;
using endoswarm::service::Request;

constexpr std::string_view secret = "outside-the-web-root-4f1c";

struct Fixture {
  fs::path dir;
  std::unique_ptr<endoswarm::store::Store> store;
  std::unique_ptr<endoswarm::service::WorkerPool> workers;  // never started: nothing simulates
  std::unique_ptr<endoswarm::service::Api> api;

  Fixture() {
    spdlog::set_level(spdlog::level::off);
    // A RAM file system when there is one: SQLite's syncs would dominate otherwise.
    const fs::path base =
        fs::is_directory("/dev/shm") ? fs::path("/dev/shm") : fs::temp_directory_path();
    dir = base / ("endoswarm-fuzz-http-" + std::to_string(::getpid()));
    fs::remove_all(dir);
    fs::create_directories(dir / "web" / "assets");
    std::ofstream(dir / "web" / "index.html") << "<!doctype html><title>endoswarm</title>";
    std::ofstream(dir / "web" / "assets" / "app.js") << "console.log(1);";
    std::ofstream(dir / "secret.txt") << secret;
    store = std::make_unique<endoswarm::store::Store>((dir / "fuzz.sqlite").string());
    workers = std::make_unique<endoswarm::service::WorkerPool>(
        *store, 1, [](const endoswarm::store::ClaimedRun&, endoswarm::service::RunControl&) {
          return endoswarm::service::ExecutedRun{};
        });
    endoswarm::service::ApiOptions options;
    options.token = "fuzz-token";
    options.web_root = dir / "web";
    api = std::make_unique<endoswarm::service::Api>(*store, *workers, options);
  }
  ~Fixture() {
    api.reset();
    workers.reset();
    store.reset();
    std::error_code ignored;
    fs::remove_all(dir, ignored);
  }
};

void answer(Fixture& fixture, const Request& request) {
  // The server hands WebSocket upgrades on /ws to the live side, not to the API.
  if (boost::beast::websocket::is_upgrade(request)) {
    const auto target = request.target();
    if (target.substr(0, target.find('?')) == "/ws") return;
  }
  const auto response = fixture.api->handle(request);
  const int status = response.result_int();
  if (status < 200 || status > 599) std::abort();
  // 500 means an exception the handler did not expect (a store fault is 503).
  if (status == 500) std::abort();
  // Problems quote the target, which may spell the secret itself; only a file
  // served (a success) must never be the one outside the root.
  if (status < 300 && response.body().find(secret) != std::string::npos) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static Fixture fixture;
  boost::asio::const_buffer rest(data, size);
  // Pipelined requests, as a keep-alive connection would deliver them.
  for (int i = 0; i < 8 && rest.size() > 0; ++i) {
    http::request_parser<http::string_body> parser;
    parser.body_limit(endoswarm::service::max_body_bytes);
    parser.header_limit(endoswarm::service::max_header_bytes);
    parser.eager(true);
    boost::beast::error_code ec;
    const std::size_t used = parser.put(rest, ec);
    rest += used;
    if (ec == http::error::need_more) {
      // The connection ended mid-request: what the parser makes of the end.
      parser.put_eof(ec);
    }
    if (ec) {
      // What the server answers a request its parser refused: a 4xx/5xx problem.
      const std::string_view received(static_cast<const char*>(rest.data()), rest.size());
      if (const auto refused = endoswarm::service::refused_request_response(ec, received)) {
        const int status = refused->result_int();
        if (status < 400 || status > 505 || refused->keep_alive()) std::abort();
      }
      return 0;
    }
    if (!parser.is_done()) return 0;
    if (const auto unsupported = endoswarm::service::unsupported_request_response(parser.get())) {
      if (unsupported->result_int() != 501) std::abort();
      return 0;  // the server closes the connection after it
    }
    answer(fixture, parser.get());
    if (used == 0) return 0;
  }
  return 0;
}
