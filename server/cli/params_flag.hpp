// The --params flag shared by `endoswarm run`, `sweep` and `plan`.
#pragma once

#include <memory>
#include <string>

namespace endoswarm::controller {
struct Params;
}

namespace endoswarm::cli {

/// Controller parameters from --params FILE, or the built-in default when empty.
/// Throws ValidationError naming the file for an invalid one.
std::shared_ptr<const controller::Params> params_from_flag(const std::string& path);

}  // namespace endoswarm::cli
