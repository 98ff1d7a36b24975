// Scenario and parameter files given on the command line or by path.
#include <filesystem>
#include <fstream>
#include <sstream>

#include "endoswarm/sim/scenario.hpp"

namespace endoswarm::sim {

nlohmann::json read_json_file(const std::string& path, std::string_view flag,
                              std::size_t max_bytes) {
  auto fail = [&](const std::string& why) -> nlohmann::json {
    throw ValidationError(std::string(flag), {{std::string(flag), "'" + path + "' " + why}});
  };
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status)) return fail("does not exist");
  if (!std::filesystem::is_regular_file(status)) return fail("is not a regular file");
  const auto size = std::filesystem::file_size(path, ec);
  if (ec) return fail("cannot be read");
  if (size > max_bytes) return fail("is larger than " + std::to_string(max_bytes >> 20) + " MiB");
  std::ifstream in(path, std::ios::binary);
  if (!in) return fail("cannot be opened for reading");
  std::ostringstream text;
  text << in.rdbuf();
  try {
    return nlohmann::json::parse(text.str());
  } catch (const nlohmann::json::parse_error& e) {
    return fail(std::string("is not valid JSON: ") + e.what());
  }
}

std::shared_ptr<const Scenario> resolve_scenario(std::string_view name_or_path,
                                                 std::string_view flag) {
  if (auto builtin = find_builtin_scenario(name_or_path)) return builtin;
  const std::string text(name_or_path);
  if (text.find('/') == std::string::npos && !text.ends_with(".json")) {
    std::string names;
    for (const auto& n : builtin_scenario_names()) names += (names.empty() ? "" : ", ") + n;
    throw ValidationError(std::string(flag),
                          {{std::string(flag), "unknown scenario '" + text + "' (built-in: " +
                                                   names + "; or the path of a .json file)"}});
  }
  const auto document = read_json_file(text, flag);
  try {
    return load_scenario(document);
  } catch (const ValidationError& e) {
    throw ValidationError("scenario file " + text, e.problems());
  }
}

}  // namespace endoswarm::sim
