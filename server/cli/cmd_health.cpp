// `endoswarm health --url http://HOST:PORT`: exits 0 only when GET
// URL/api/health answers 200 with status "ok" (the container's HEALTHCHECK).
#include <CLI/CLI.hpp>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli/commands.hpp"
#include "cli/http_client.hpp"

namespace endoswarm::cli {
namespace {

int check_health(const std::string& url, double timeout_s) {
  const auto target = parse_http_url(url);
  try {
    const auto answer = http_call(target, "GET", "/api/health", "", "", timeout_s);
    const auto body = nlohmann::json::parse(answer.body, nullptr, false);
    const bool healthy =
        answer.status == 200 && body.is_object() && body.value("status", "") == "ok";
    std::cout << (healthy ? "healthy" : "unhealthy") << ": " << answer.status << " " << answer.body
              << "\n";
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
