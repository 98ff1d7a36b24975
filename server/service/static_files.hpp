// Static files of the dashboard (--web-root): GET and HEAD only, correct
// content types, index.html for directories, and nothing outside the root —
// no "..", no NUL, no symlink that leads out of it.
#pragma once

#include <filesystem>
#include <optional>
#include <string_view>

#include "service/http_types.hpp"

namespace endoswarm::service {

class StaticFiles {
 public:
  /// An empty `root` serves nothing.
  explicit StaticFiles(const std::filesystem::path& root);

  /// The file for `request` (whose path is `path`, without the query), or
  /// nullopt when there is none; throws HttpError for a forbidden path.
  std::optional<Response> serve(const Request& request, std::string_view path) const;

  bool enabled() const { return !root_.empty(); }

 private:
  std::filesystem::path root_;
};

/// The Content-Type for a file name's extension.
std::string_view content_type_for(std::string_view file_name);

/// Decodes %XX escapes; nullopt for a malformed escape.
std::optional<std::string> percent_decode(std::string_view text);

}  // namespace endoswarm::service
