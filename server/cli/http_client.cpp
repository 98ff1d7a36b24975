#include "cli/http_client.hpp"

#include <boost/asio/connect.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <cstdlib>
#include <fstream>

#include "cli/commands.hpp"

namespace endoswarm::cli {

namespace beast = boost::beast;
namespace http = beast::http;
namespace net = boost::asio;

HttpUrl parse_http_url(const std::string& url, const std::string& flag) {
  constexpr std::string_view scheme = "http://";
  if (url.rfind(scheme, 0) != 0) throw UsageError(flag + ": '" + url + "' must start with http://");
  std::string rest = url.substr(scheme.size());
  while (!rest.empty() && rest.back() == '/') rest.pop_back();
  if (rest.find('/') != std::string::npos)
    throw UsageError(flag + ": '" + url + "' must be http://HOST:PORT without a path");
  const auto colon = rest.rfind(':');
  HttpUrl parsed{rest.substr(0, colon), colon == std::string::npos ? "80" : rest.substr(colon + 1)};
  if (parsed.host.empty() || parsed.port.empty() ||
      parsed.port.find_first_not_of("0123456789") != std::string::npos)
    throw UsageError(flag + ": '" + url + "' must be http://HOST:PORT");
  return parsed;
}

HttpAnswer http_call(const HttpUrl& url, const std::string& method, const std::string& target,
                     const std::string& body, const std::string& token, double timeout_s) {
  net::io_context io;
  beast::tcp_stream stream(io);
  net::ip::tcp::resolver resolver(io);
  const auto endpoints = resolver.resolve(url.host, url.port);
  http::request<http::string_body> request(http::string_to_verb(method), target, 11);
  request.set(http::field::host, url.host);
  request.set(http::field::user_agent, "endoswarm-cli");
  if (!token.empty()) request.set(http::field::authorization, "Bearer " + token);
  if (!body.empty()) {
    request.set(http::field::content_type, "application/json");
    request.body() = body;
  }
  request.prepare_payload();
  beast::flat_buffer buffer;
  http::response_parser<http::string_body> parser;
  parser.body_limit(std::size_t{64} << 20);
  // Connect, write and read asynchronously: only asynchronous operations keep
  // the stream's deadline (a synchronous read waits for ever on a server that
  // accepts and never answers).
  stream.expires_after(std::chrono::milliseconds(static_cast<long long>(timeout_s * 1000)));
  beast::error_code failure;
  stream.async_connect(endpoints, [&](beast::error_code ec, const auto&) {
    if (ec) return void(failure = ec);
    http::async_write(stream, request, [&](beast::error_code ec, std::size_t) {
      if (ec) return void(failure = ec);
      http::async_read(stream, buffer, parser,
                       [&](beast::error_code ec, std::size_t) { failure = ec; });
    });
  });
  io.run();
  if (failure) throw beast::system_error(failure);
  beast::error_code ec;
  stream.socket().shutdown(net::ip::tcp::socket::shutdown_both, ec);
  return {static_cast<int>(parser.get().result_int()), parser.get().body()};
}

std::string token_from(const std::string& token_file) {
  if (token_file.empty()) {
    const char* token = std::getenv("ENDOSWARM_TOKEN");
    return token ? token : "";
  }
  std::ifstream in(token_file);
  if (!in) throw UsageError("--token-file: cannot read '" + token_file + "'");
  std::string token;
  std::getline(in, token);
  while (!token.empty() && (token.back() == '\r' || token.back() == ' ')) token.pop_back();
  if (token.empty()) throw UsageError("--token-file: '" + token_file + "' holds no token");
  return token;
}

}  // namespace endoswarm::cli
