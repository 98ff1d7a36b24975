// The --controller flag shared by `endoswarm run`, `sweep` and `reproduce`.
#pragma once

#include <string>

#include "endoswarm/sim/run.hpp"

namespace endoswarm::cli {

/// The flag's help text.
inline constexpr const char* controller_flag_help =
    "Controller: neural_endocrine (the paper's) or fsm (the finite-state-machine baseline)";

/// "neural_endocrine" or "fsm"; throws UsageError naming the flag otherwise.
sim::ControllerKind controller_from_flag(const std::string& text);

}  // namespace endoswarm::cli
