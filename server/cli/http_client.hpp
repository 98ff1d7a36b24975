// A small blocking HTTP/1.1 client (Boost.Beast) for the commands that talk to
// a running service: `endoswarm health` and `endoswarm collect --into`.
#pragma once

#include <string>

namespace endoswarm::cli {

struct HttpUrl {
  std::string host;
  std::string port;
};

/// "http://HOST[:PORT]" (no path); throws UsageError naming `flag` otherwise.
HttpUrl parse_http_url(const std::string& url, const std::string& flag = "--url");

struct HttpAnswer {
  int status = 0;
  std::string body;
};

/// One request on a fresh connection; throws std::exception when there is no answer
/// within `timeout_s`. `token`, when set, goes as "Authorization: Bearer".
HttpAnswer http_call(const HttpUrl& url, const std::string& method, const std::string& target,
                     const std::string& body, const std::string& token, double timeout_s);

/// The bearer token from --token-file (first line), or else ENDOSWARM_TOKEN, or "".
std::string token_from(const std::string& token_file);

}  // namespace endoswarm::cli
