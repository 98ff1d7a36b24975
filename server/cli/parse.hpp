// Parsing of the compact flag values the CLI accepts, e.g. `--robots 1-7` and
// `--checkpoints 300,1200`. Errors throw UsageError naming the flag.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace endoswarm::cli {

/// "5" -> {5}; "1-7" -> {1,...,7}; "1,3,5" -> {1,3,5}; "1-3,7" -> {1,2,3,7}.
/// Every value must lie in [min, max]; the result is sorted and without repeats.
std::vector<int> parse_int_set(std::string_view flag, std::string_view text, int min, int max);

/// "300,1200" -> {300, 1200}; each a finite number; the result is sorted and unique.
std::vector<double> parse_number_list(std::string_view flag, std::string_view text);

/// The shortest text that reads back as `v` (JSON's number form: 300.0, 0.1,
/// 1e+300), for echoing flag values in messages and reports.
std::string format_number(double v);

}  // namespace endoswarm::cli
