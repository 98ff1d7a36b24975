// The report of `endoswarm reproduce`: Markdown with the statistics, the
// findings and the boxplot figures (SVG, drawn by gnuplot as a child process)
// of a sim::Reproduction (sim/include/endoswarm/sim/reproduce.hpp, which runs
// the studies and computes every number); this only renders them.
#pragma once

#include <filesystem>
#include <string>

#include "endoswarm/sim/reproduce.hpp"

namespace endoswarm::cli {

/// Throws std::runtime_error with a clear message when no gnuplot is on PATH.
void require_gnuplot();

/// Writes `report_file` (Markdown) and its figures into `figures_dir` (SVG
/// and the gnuplot data and script), links relative to the report's folder.
/// `params_source` names where the parameters came from ("the built-in
/// controller/params/default.json", or the --params file in backquotes).
void write_report(const sim::Reproduction& reproduction, const std::string& params_source,
                  const std::filesystem::path& report_file,
                  const std::filesystem::path& figures_dir);

}  // namespace endoswarm::cli
