// Fuzzes the scenario loader: the bytes as a whole scenario document, and (when
// they are an object) as a merge patch over world1, which reaches the geometric
// checks that a random document rarely gets past. Only ValidationError may
// come out.
#include <cstdint>
#include <nlohmann/json.hpp>

#include "endoswarm/sim/scenario.hpp"

namespace {
void load(const nlohmann::json& document) {
  try {
    endoswarm::sim::load_scenario(document);
  } catch (const endoswarm::ValidationError&) {
  }
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto input = nlohmann::json::parse(data, data + size, nullptr, false);
  if (input.is_discarded()) return 0;
  load(input);
  if (input.is_object()) {
    static const nlohmann::json world1 =
        endoswarm::sim::scenario_document(*endoswarm::sim::find_builtin_scenario("world1"));
    auto patched = world1;
    patched.merge_patch(input);
    load(patched);
  }
  return 0;
}
