// Backpropagation training of the taxis networks against the target responses
// of behaviours.hpp, and the hand-set rest of the default parameter file.
// Seeded and with a fixed epoch count: the same settings give the same bits.
#pragma once

#include <array>
#include <cstdint>
#include <nlohmann/json.hpp>

#include "endoswarm/controller/params.hpp"

namespace endoswarm::controller {

/// Mean squared error per output (fractions of max wheel speed) on a sample set.
struct TrainingResult {
  double initial_loss = 0.0;
  double final_loss = 0.0;
};

/// Trains `network` (its inputs and hidden sizes set; weights are replaced by
/// a seeded initialisation) with full-batch Adam on `settings.samples` seeded
/// samples for `settings.epochs` epochs, at hormone concentration 1.
TrainingResult train_network(Taxis taxis, NetworkParams& network, const TrainingParams& settings);

/// Mean squared error of the network (at concentration 1) against the target
/// response on `samples` fresh samples drawn with `seed`.
double network_loss(Taxis taxis, const NetworkParams& network, std::size_t samples,
                    std::uint64_t seed);

/// The hand-set part of the default parameters (glands, wander, fixed action
/// patterns, training settings, network sizes) with empty weights.
nlohmann::json hand_set_document();

/// The weights of a trained network as the parameter file writes them.
nlohmann::json network_json(const NetworkParams& network);

/// hand_set_document() with every taxis network trained: default.json.
/// `results`, when given, receives each network's losses.
nlohmann::json trained_document(std::array<TrainingResult, taxis_count>* results = nullptr);

/// The text of a parameter file: dump(2) plus a trailing newline.
std::string params_file_text(const nlohmann::json& document);

}  // namespace endoswarm::controller
