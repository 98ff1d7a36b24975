// `endoswarm train --out FILE`: trains every taxis network by backpropagation
// and writes the full parameter file (hand-set values plus trained weights).
// With the built-in settings it regenerates controller/params/default.json
// byte for byte.
#include <CLI/CLI.hpp>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>

#include "cli/commands.hpp"
#include "endoswarm/controller/params.hpp"
#include "endoswarm/controller/training.hpp"

namespace endoswarm::cli {

void add_train_command(CLI::App& app, Context& context) {
  auto out_path = std::make_shared<std::string>();
  CLI::App* train = app.add_subcommand(
      "train", "Train the taxis networks and write the full controller parameter file");
  train->add_option("--out", *out_path, "File to write the parameter JSON to")->required();
  train->callback([out_path, &context] {
    namespace ctl = endoswarm::controller;
    std::array<ctl::TrainingResult, ctl::taxis_count> results;
    const nlohmann::json document = ctl::trained_document(&results);
    ctl::load_params(document);  // the written file must load
    std::ofstream file(*out_path, std::ios::binary | std::ios::trunc);
    file << ctl::params_file_text(document);
    file.close();
    if (!file) {
      std::cerr << "endoswarm: cannot write " << *out_path << "\n";
      context.exit_code = exit_failure;
      return;
    }
    // A one-line JSON summary: each network's loss before and after training.
    nlohmann::json summary = {{"out", *out_path}, {"networks", nlohmann::json::object()}};
    for (std::size_t i = 0; i < ctl::taxis_count; ++i)
      summary["networks"][std::string(ctl::taxis_name(static_cast<ctl::Taxis>(i)))] = {
          {"initial_loss", results[i].initial_loss}, {"final_loss", results[i].final_loss}};
    std::cout << summary.dump() << "\n";
    context.exit_code = exit_ok;
  });
}

}  // namespace endoswarm::cli
