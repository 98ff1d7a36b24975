// Data files compiled into the binary by the CMake function endoswarm_embed
// (cmake/EndoswarmEmbed.cmake): parameter files, scenarios, migrations. Each
// module that embeds files gets `std::span<const EmbeddedFile> NS::embedded_files()`.
#pragma once

#include <optional>
#include <span>
#include <string_view>

namespace endoswarm {

struct EmbeddedFile {
  std::string_view name;  // file name without its directory, e.g. "world1.json"
  std::string_view text;
};

/// The file called `name` among `files`, if there is one.
inline std::optional<std::string_view> find_embedded(std::span<const EmbeddedFile> files,
                                                     std::string_view name) {
  for (const auto& f : files)
    if (f.name == name) return f.text;
  return std::nullopt;
}

}  // namespace endoswarm

#define ENDOSWARM_DECLARE_EMBEDDED(ns)                         \
  namespace ns {                                               \
  std::span<const ::endoswarm::EmbeddedFile> embedded_files(); \
  }
