#include "service/static_files.hpp"

#include <fstream>
#include <sstream>

#include "service/problem.hpp"

namespace endoswarm::service {
namespace fs = std::filesystem;

std::string_view content_type_for(std::string_view file_name) {
  const auto dot = file_name.rfind('.');
  const std::string_view ext = dot == std::string_view::npos ? "" : file_name.substr(dot + 1);
  if (ext == "html" || ext == "htm") return "text/html; charset=utf-8";
  if (ext == "js" || ext == "mjs") return "text/javascript; charset=utf-8";
  if (ext == "css") return "text/css; charset=utf-8";
  if (ext == "json" || ext == "map") return "application/json";
  if (ext == "svg") return "image/svg+xml";
  if (ext == "png") return "image/png";
  if (ext == "jpg" || ext == "jpeg") return "image/jpeg";
  if (ext == "gif") return "image/gif";
  if (ext == "ico") return "image/x-icon";
  if (ext == "webp") return "image/webp";
  if (ext == "woff2") return "font/woff2";
  if (ext == "woff") return "font/woff";
  if (ext == "txt") return "text/plain; charset=utf-8";
  if (ext == "wasm") return "application/wasm";
  return "application/octet-stream";
}

std::optional<std::string> percent_decode(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  auto hex = [](char c) -> int {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
  };
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] != '%') {
      out.push_back(text[i]);
      continue;
    }
    if (i + 2 >= text.size()) return std::nullopt;
    const int high = hex(text[i + 1]), low = hex(text[i + 2]);
    if (high < 0 || low < 0) return std::nullopt;
    out.push_back(static_cast<char>(high * 16 + low));
    i += 2;
  }
  return out;
}

StaticFiles::StaticFiles(const fs::path& root) {
  if (root.empty()) return;
  std::error_code error;
  root_ = fs::canonical(root, error);
  if (error) root_.clear();
}

std::optional<Response> StaticFiles::serve(const Request& request, std::string_view path) const {
  if (root_.empty()) return std::nullopt;
  const auto decoded = percent_decode(path);
  if (!decoded) throw HttpError(http::status::bad_request, "malformed percent-escape in the path");
  std::string relative = *decoded;
  if (relative.empty() || relative.front() != '/')
    throw HttpError(http::status::bad_request, "the path must start with /");
  if (relative.find('\0') != std::string::npos || relative.find('\\') != std::string::npos)
    throw HttpError(http::status::bad_request, "the path holds a forbidden character");
  // Reject any ".." segment outright.
  std::stringstream segments(relative);
  for (std::string segment; std::getline(segments, segment, '/');)
    if (segment == "..") throw HttpError(http::status::forbidden, "the path leaves the web root");
  if (relative.back() == '/') relative += "index.html";

  std::error_code error;
  fs::path candidate = fs::weakly_canonical(root_ / fs::path(relative.substr(1)), error);
  if (error) return std::nullopt;
  // After resolving symlinks the file must still lie inside the root.
  const auto root_text = root_.native() + "/";
  if (candidate.native().compare(0, root_text.size(), root_text) != 0)
    throw HttpError(http::status::forbidden, "the path leaves the web root");
  if (fs::is_directory(candidate, error)) candidate /= "index.html";
  if (!fs::is_regular_file(candidate, error)) return std::nullopt;

  std::ifstream in(candidate, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream content;
  content << in.rdbuf();

  Response response(http::status::ok, request.version());
  response.set(http::field::content_type, content_type_for(candidate.filename().native()));
  response.set(http::field::cache_control, "no-cache");
  response.set("X-Content-Type-Options", "nosniff");
  response.body() = content.str();
  response.keep_alive(request.keep_alive());
  response.prepare_payload();
  if (request.method() == http::verb::head) {
    const auto size = response.body().size();
    response.body().clear();
    response.content_length(size);
  }
  return response;
}

}  // namespace endoswarm::service
