// Accumulates a run's metrics tick by tick: time in each behaviour, flocking
// (mean nearest-neighbour distance) and dispersion (fraction of arena cells
// visited), and builds the metrics JSON at the end.
#pragma once

#include <array>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "endoswarm/controller/controller.hpp"
#include "endoswarm/sim/run.hpp"
#include "endoswarm/sim/world.hpp"
#include "grid.hpp"

namespace endoswarm::sim {

class MetricsRecorder {
 public:
  /// `glands`: the controller's gland names (empty for the FSM baseline).
  MetricsRecorder(const World& world, double duration_s, std::vector<std::string> glands = {});

  /// After each tick: the snapshots of every robot's controller.
  void on_tick(const World& world, std::span<const controller::Snapshot* const> snapshots);
  /// The metrics document (collected, per_robot, crashes, ... , series).
  nlohmann::json finish(const World& world, const std::vector<Event>& events) const;

 private:
  void sample(const World& world);
  double mean_nearest_neighbour_m(const World& world) const;

  double tick_s_;
  long long ticks_ = 0;
  long long sample_every_ticks_, series_every_ticks_;
  double cell_m_;
  double entrance_radius2_;  // the scenario's entrance_radius_m, squared
  int cells_x_, cells_y_;
  std::vector<std::uint8_t> visited_;
  long long visited_count_ = 0;
  std::array<double, 4> fap_s_{};  // robot-seconds by controller::Fap
  std::array<double, controller::behaviour_count> dominant_s_{};
  double docked_s_ = 0;
  double beacon_s_ = 0;  // robot-seconds with the beacon lit (the signal-bin reflex)
  double entrance_carrying_s_ = 0;  // robot-seconds carrying near a bin's entrance
  std::vector<std::string> glands_;
  std::array<double, controller::max_glands> concentration_sum_{};  // over active robot-ticks
  long long active_ticks_ = 0;
  double nn_sum_m_ = 0;
  long long nn_samples_ = 0;
  nlohmann::json series_ = nlohmann::json::array();
  mutable UniformGrid nn_grid_;  // robots by position, for the nearest neighbours
};

}  // namespace endoswarm::sim
