#include "cli/controller_flag.hpp"

#include "cli/commands.hpp"

namespace endoswarm::cli {

sim::ControllerKind controller_from_flag(const std::string& text) {
  sim::ControllerKind kind{};
  if (!sim::parse_controller_kind(text, kind))
    throw UsageError("--controller: '" + text + "' is not a controller (neural_endocrine or fsm)");
  return kind;
}

}  // namespace endoswarm::cli
