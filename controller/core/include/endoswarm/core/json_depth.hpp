// Nesting depth of a JSON value, computed without recursion. nlohmann::json
// parses and destroys deep documents iteratively, but dump() and merge_patch()
// recurse: a body of 100 000 nested objects (well under the 1 MiB request
// limit) overflowed the stack of a network thread. Inputs are checked with this
// before anything recursive touches them.
#pragma once

#include <nlohmann/json.hpp>
#include <utility>
#include <vector>

namespace endoswarm {

/// Deepest JSON documents endoswarm accepts anywhere (default.json needs 4).
inline constexpr int max_json_depth = 32;

/// Whether `value` has containers nested more than `limit` deep (a scalar is
/// depth 0, `[]` and `{}` are 1, `[[1]]` is 2).
inline bool nested_deeper_than(const nlohmann::json& value, int limit) {
  std::vector<std::pair<const nlohmann::json*, int>> pending{{&value, 0}};
  while (!pending.empty()) {
    const auto [node, depth] = pending.back();
    pending.pop_back();
    if (!node->is_structured()) continue;
    if (depth + 1 > limit) return true;
    for (const auto& child : *node) pending.emplace_back(&child, depth + 1);
  }
  return false;
}

}  // namespace endoswarm
