// `endoswarm health --url http://HOST:PORT`: exits 0 only when GET
// URL/api/health answers 200 with status "ok" (the container's HEALTHCHECK).
#include <CLI/CLI.hpp>
#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/commands.hpp"
#include "cli/http_client.hpp"

namespace endoswarm::cli {
namespace {

namespace beast = boost::beast;
namespace http = beast::http;
namespace net = boost::asio;

int check_health(const std::string& url, double timeout_s) {
  const auto target = parse_http_url(url);
  try {
    net::io_context io;
    beast::tcp_stream stream(io);
    stream.expires_after(std::chrono::milliseconds(static_cast<long long>(timeout_s * 1000)));
    net::ip::tcp::resolver resolver(io);
    stream.connect(resolver.resolve(target.host, target.port));
    http::request<http::empty_body> request(http::verb::get, "/api/health", 11);
    request.set(http::field::host, target.host);
    request.set(http::field::user_agent, "endoswarm-health");
    http::write(stream, request);
    beast::flat_buffer buffer;
    http::response<http::string_body> response;
    http::read(stream, buffer, response);
    beast::error_code ec;
    stream.socket().shutdown(net::ip::tcp::socket::shutdown_both, ec);
    const auto body = nlohmann::json::parse(response.body(), nullptr, false);
    const bool healthy = response.result() == http::status::ok && body.is_object() &&
                         body.value("status", "") == "ok";
    std::cout << (healthy ? "healthy" : "unhealthy") << ": " << response.result_int() << " "
              << response.body() << "\n";
    return healthy ? exit_ok : exit_failure;
  } catch (const std::exception& e) {
    std::cerr << "endoswarm health: " << url << " did not answer: " << e.what() << "\n";
    return exit_failure;
  }
}

}  // namespace

void add_health_command(CLI::App& app, Context& context) {
  auto url = std::make_shared<std::string>("http://127.0.0.1:8080");
  auto timeout_s = std::make_shared<double>(5.0);
  auto* command = app.add_subcommand("health", "Exit 0 when a running service answers healthy");
  command->add_option("--url", *url, "Base URL of the service, http://HOST:PORT")
      ->capture_default_str();
  command->add_option("--timeout-s", *timeout_s, "Give up after this many seconds")
      ->check(CLI::Range(0.1, 600.0))
      ->capture_default_str();
  command->callback(
      [url, timeout_s, &context] { context.exit_code = check_health(*url, *timeout_s); });
}

}  // namespace endoswarm::cli
