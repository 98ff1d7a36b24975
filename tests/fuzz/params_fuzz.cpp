// Fuzzes the controller parameter loader: the bytes as a whole parameter file,
// and (when an object) as overrides merged over default.json — what an
// experiment's "params" field does. Only ValidationError may come out.
#include <cstdint>
#include <nlohmann/json.hpp>

#include "endoswarm/controller/params.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto input = nlohmann::json::parse(data, data + size, nullptr, false);
  if (input.is_discarded()) return 0;
  try {
    endoswarm::controller::load_params(input);
  } catch (const endoswarm::ValidationError&) {
  }
  if (input.is_object()) {
    try {
      endoswarm::controller::params_with_overrides(input);
    } catch (const endoswarm::ValidationError&) {
    }
  }
  return 0;
}
