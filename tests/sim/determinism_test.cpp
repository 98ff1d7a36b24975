// Determinism, as Box2D's own test does it: hash a run's trace and final
// state with FNV-1a over the bytes of doubles in a fixed order, and compare
// with a committed value. Two runs: world1 driven by a fixed scripted
// controller (independent of the neural-endocrine parameters, so its constant
// changes only when the simulator does), and the full run loop with the real
// neural-endocrine controller (its constant changes also when the model or
// default.json does). The run loop's repeatability across threads is also
// checked by JSON in run_test.cpp.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <nlohmann/json.hpp>
#include <thread>

#include "endoswarm/sim/run.hpp"
#include "endoswarm/sim/scenario.hpp"
#include "endoswarm/sim/world.hpp"

namespace endoswarm::sim {
namespace {

using controller::Action;
using controller::BlobKind;
using controller::GripperCommand;
using controller::Perception;

class Fnv1a {
 public:
  void add(double v) {
    unsigned char bytes[sizeof v];
    std::memcpy(bytes, &v, sizeof v);
    for (const unsigned char b : bytes) hash_ = (hash_ ^ b) * 0x100000001b3ULL;
  }
  std::uint64_t value() const { return hash_; }

 private:
  std::uint64_t hash_ = 0xcbf29ce484222325ULL;
};

// Avoid obstacles with the sonars, steer to the nearest rubbish or (carrying) the
// bin, grab and drop when close; dock when low.
Action scripted(const Perception& p) {
  Action a;
  double forward = 0.4, turn = 0.0;
  const double near_m = std::min(p.sonar_left_m, p.sonar_right_m);
  const BlobKind goal = p.carrying ? BlobKind::bin : BlobKind::rubbish;
  for (std::size_t i = 0; i < p.blob_count; ++i) {
    if (p.blobs[i].kind != goal) continue;
    turn = 0.8 * p.blobs[i].bearing_rad;
    if (goal == BlobKind::rubbish && p.blobs[i].distance_m < 0.4) a.gripper = GripperCommand::close;
    if (goal == BlobKind::bin && p.blobs[i].distance_m < 0.7) a.gripper = GripperCommand::open;
    break;
  }
  if (near_m < 1.0) {
    forward = 0.1;
    turn = p.sonar_left_m < p.sonar_right_m ? -1.2 : 1.2;
  }
  a.beacon_on = p.carrying;
  a.left_wheel_mps = forward - turn * 0.165;
  a.right_wheel_mps = forward + turn * 0.165;
  return a;
}

std::uint64_t scripted_run_hash(int robots, int ticks, std::uint64_t seed) {
  World world(find_builtin_scenario("world1"), robots, seed);
  std::vector<Action> actions(robots);
  std::vector<Event> events;
  Fnv1a h;
  for (int t = 0; t < ticks; ++t) {
    for (int i = 0; i < robots; ++i) actions[i] = scripted(world.sense(i));
    world.step(actions, events);
    if (t % 10 != 0) continue;
    for (int i = 0; i < robots; ++i) {
      const auto& r = world.robot(i);
      for (const double v : {r.x_m, r.y_m, r.theta_rad, r.speed_mps, r.battery_j}) h.add(v);
    }
  }
  for (int i = 0; i < robots; ++i) {
    const auto& r = world.robot(i);
    for (const double v : {r.x_m, r.y_m, r.theta_rad, r.distance_m, r.battery_j,
                           static_cast<double>(r.collected), static_cast<double>(r.crashes)})
      h.add(v);
  }
  for (const auto& e : events) {
    h.add(e.t_s);
    h.add(e.robot);
    h.add(static_cast<double>(e.kind));
    h.add(e.success);
  }
  h.add(world.collected());
  return h.value();
}

TEST(Determinism, ScriptedWorld1RunMatchesTheCommittedHash) {
  const std::uint64_t hash = scripted_run_hash(5, 3000, 42);
  EXPECT_EQ(hash, scripted_run_hash(5, 3000, 42));
  constexpr std::uint64_t committed = 0xcfebb83d02c782f1ULL;
  EXPECT_EQ(hash, committed) << "hash 0x" << std::hex << hash;
}

// A 120 s world1 run of 5 robots with the default neural-endocrine controller:
// the trace every second (poses, speeds, batteries, patterns, every gland's
// activation and concentration), the events, the checkpoints and each robot's
// collected count and distance. (It has 5 pickups and 2 drops, 2 pieces in the bin.)
std::uint64_t neural_endocrine_run_hash() {
  RunConfig c;
  c.scenario = find_builtin_scenario("world1");
  c.robots = 5;
  c.duration_s = 120;
  c.seed = 42;
  c.checkpoints_s = {60, 120};
  c.trace_interval_s = 1.0;
  const RunResult r = run(c);
  Fnv1a h;
  for (const auto& row : r.trace) {
    for (const double v : {row.t_s, static_cast<double>(row.robot), row.x_m, row.y_m,
                           row.theta_rad, row.speed_mps, row.battery,
                           static_cast<double>(row.carrying), static_cast<double>(row.beacon),
                           static_cast<double>(row.crashed), static_cast<double>(row.behaviour)})
      h.add(v);
    for (std::size_t g = 0; g < r.gland_names.size(); ++g) {
      h.add(row.activation[g]);
      h.add(row.concentration[g]);
    }
  }
  for (const auto& e : r.events) {
    h.add(e.t_s);
    h.add(e.robot);
    h.add(static_cast<double>(e.kind));
    h.add(e.success);
  }
  for (const auto& cp : r.checkpoints) {
    h.add(cp.t_s);
    for (const int n : cp.per_robot) h.add(n);
  }
  const auto m = r.metrics();
  for (const auto& n : m["per_robot"]) h.add(n.get<double>());
  for (const auto& d : m["distance_per_robot_m"]) h.add(d.get<double>());
  return h.value();
}

// The real controller's behaviour, pinned exactly. When the model, default.json,
// the simulator or world1 change on purpose, the constant changes: run
//   build/ci/tests/sim_tests --gtest_filter='Determinism.NeuralEndocrine*'
// take the printed hash, check that the dev (clang) build prints the same one,
// and commit it with the change that moved it (docs/simulation.md, Determinism).
// A refactoring or optimisation meant to be exact must leave it alone.
TEST(Determinism, NeuralEndocrineWorld1RunMatchesTheCommittedHashOnAnyThread) {
  const std::uint64_t hash = neural_endocrine_run_hash();
  std::uint64_t on_other_threads[2] = {};
  std::thread a([&] { on_other_threads[0] = neural_endocrine_run_hash(); });
  std::thread b([&] { on_other_threads[1] = neural_endocrine_run_hash(); });
  a.join();
  b.join();
  EXPECT_EQ(on_other_threads[0], hash);
  EXPECT_EQ(on_other_threads[1], hash);
  constexpr std::uint64_t committed = 0x4916ceb4d3d5d8d2ULL;
  EXPECT_EQ(hash, committed) << "hash 0x" << std::hex << hash;
}

}  // namespace
}  // namespace endoswarm::sim
