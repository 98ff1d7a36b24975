#include "cli/params_flag.hpp"

#include "endoswarm/controller/params.hpp"
#include "endoswarm/sim/scenario.hpp"

namespace endoswarm::cli {

std::shared_ptr<const controller::Params> params_from_flag(const std::string& path) {
  if (path.empty()) return controller::default_params();
  const auto document = sim::read_json_file(path, "--params");
  try {
    return controller::load_params(document);
  } catch (const ValidationError& e) {
    throw ValidationError("parameter file " + path, e.problems());
  }
}

}  // namespace endoswarm::cli
