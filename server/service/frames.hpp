// The live view's wire format (docs/live.md): a run's WorldView and Frames as
// the JSON the dashboard reads, for /ws and for the world stored to replay a
// run. Field names and rounding live here and nowhere else.
#pragma once

#include <nlohmann/json.hpp>
#include <vector>

#include "endoswarm/sim/frame.hpp"

namespace endoswarm::service {

/// The world message's body: scenario, arena, obstacles, bin (the first, or
/// null) and bins, chargers, rubbish, robots, robot_size_m and glands, at full
/// precision.
nlohmann::json to_json(const sim::WorldView& world);

/// A frame's body: t_s, collected, robots [{id, x, y, theta, carrying, beacon,
/// battery, behaviour, hormones {gland: concentration}, docked, crashed}] and
/// rubbish [[x, y], ...]. Positions are rounded to 1 mm, theta to 1 mrad, the
/// battery to 0.1 %, concentrations to 1e-4 (what a viewer can see: a frame
/// prints in a few digits instead of 17, which halves a 1000-robot frame and
/// its serialisation). t_s is exact.
nlohmann::json to_json(const sim::Frame& frame);

/// to_json(Frame) into one document kept from frame to frame: the first frame
/// (or one with other robots or glands) builds every robot's object, later ones
/// overwrite its numbers, flags and behaviour name in place. At 1000 robots a
/// frame built afresh is ~20 000 allocations (and as many frees) on the run's
/// thread. One per run, used on the run's thread.
class FrameJson {
 public:
  /// The frame as to_json(frame) gives it; valid until the next update.
  const nlohmann::json& update(const sim::Frame& frame);

 private:
  void build(const sim::Frame& frame);
  struct Slots {
    double *x, *y, *theta, *battery;
    bool *carrying, *beacon, *docked, *crashed;
    std::string* behaviour;
    std::vector<double*> hormones;
  };
  nlohmann::json document_;
  std::vector<Slots> slots_;
  std::vector<std::string> glands_;
};

}  // namespace endoswarm::service
