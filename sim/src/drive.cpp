// The actuators (drive.hpp): gripper, wheel targets, velocity control in the
// Box2D substeps, halting.
#include "drive.hpp"

#include <box2d/box2d.h>

#include <algorithm>
#include <chrono>
#include <cmath>

namespace endoswarm::sim {

using controller::Action;
using controller::AttemptOutcome;
using controller::GripperCommand;

void use_gripper(WorldState& state, int i, GripperCommand command, std::vector<Event>& events,
                 double t) {
  const Scenario& sc = state.sc;
  auto& pieces = state.pieces;
  auto& free_pieces = state.free_pieces;
  auto& r = state.robots[i];
  if (command == GripperCommand::hold) return;
  if (command == GripperCommand::close) {
    int best = -1;
    double best_d = 1e300;
    if (!r.carrying) {
      const double reach = sc.robot.length_m / 2 + sc.robot.gripper_reach_m;
      const double cs = std::cos(r.theta_rad), sn = std::sin(r.theta_rad);
      free_pieces.for_each_near({r.x_m, r.y_m}, reach, [&](int id) {
        const Vec2 d = pieces[id].position - Vec2{r.x_m, r.y_m};
        const double ahead = cs * d.x + sn * d.y, side = -sn * d.x + cs * d.y;
        if (ahead < 0 || ahead > reach || std::abs(side) > sc.robot.gripper_width_m / 2) return;
        const double dist = length(d);
        if (dist < best_d || (dist == best_d && id < best)) best = id, best_d = dist;
      });
    }
    if (best >= 0) {
      free_pieces.erase(pieces[best].position, best);
      pieces[best].state = PieceState::carried;
      r.carrying = true;
      state.carried[i] = best;
    }
    r.last_gripper = best >= 0 ? AttemptOutcome::succeeded : AttemptOutcome::failed;
    events.push_back({t, i, EventKind::pickup, best >= 0});
    return;
  }
  // Open: into the bin when inside a bin zone, else the piece falls to the floor.
  bool in_bin = false;
  for (const auto& b : sc.bins)
    in_bin = in_bin || (r.x_m > b.zone_min.x && r.x_m < b.zone_max.x && r.y_m > b.zone_min.y &&
                        r.y_m < b.zone_max.y);
  const bool success = r.carrying && in_bin;
  if (r.carrying) {
    const int id = state.carried[i];
    r.carrying = false;
    state.carried[i] = -1;
    pieces[id].position = {r.x_m, r.y_m};
    if (success) {
      pieces[id].state = PieceState::binned;
      ++r.collected;
      ++state.collected;
    } else {
      pieces[id].state = PieceState::free;
      free_pieces.insert(pieces[id].position, id);
    }
  }
  r.last_gripper = success ? AttemptOutcome::succeeded : AttemptOutcome::failed;
  events.push_back({t, i, EventKind::drop, success});
}

void set_wheel_targets(WorldState& state, int i, const Action& a) {
  auto& target_speed_mps = state.target_speed_mps;
  auto& target_turn_radps = state.target_turn_radps;
  const auto& rb = state.sc.robot;
  const auto& r = state.robots[i];
  if (stopped(r) || r.docked || r.stalled_until_s > state.time_s()) {
    target_speed_mps[i] = target_turn_radps[i] = 0;
    return;
  }
  const double left = std::clamp(a.left_wheel_mps, -rb.max_wheel_speed_mps, rb.max_wheel_speed_mps);
  const double right =
      std::clamp(a.right_wheel_mps, -rb.max_wheel_speed_mps, rb.max_wheel_speed_mps);
  target_speed_mps[i] = std::clamp((left + right) / 2, -rb.max_speed_mps, rb.max_speed_mps);
  target_turn_radps[i] =
      std::clamp((right - left) / rb.wheel_base_m, -rb.max_turn_rate_radps, rb.max_turn_rate_radps);
}

void step_physics(WorldState& state) {
  const Scenario& sc = state.sc;
  const auto& bodies = state.bodies;
  auto& commanded_speed_mps = state.commanded_speed_mps;
  auto& commanded_turn_radps = state.commanded_turn_radps;
  const auto& target_speed_mps = state.target_speed_mps;
  const auto& target_turn_radps = state.target_turn_radps;
  const auto start = std::chrono::steady_clock::now();
  const double dt = sc.timing.tick_s / sc.timing.substeps;
  for (int s = 0; s < sc.timing.substeps; ++s) {
    for (std::size_t i = 0; i < bodies.size(); ++i) {
      if (bodies[i]->GetType() != b2_dynamicBody) continue;
      const double dv = sc.robot.max_linear_accel_mps2 * dt;
      const double dw = sc.robot.max_angular_accel_radps2 * dt;
      commanded_speed_mps[i] += std::clamp(target_speed_mps[i] - commanded_speed_mps[i], -dv, dv);
      commanded_turn_radps[i] +=
          std::clamp(target_turn_radps[i] - commanded_turn_radps[i], -dw, dw);
      const float angle = bodies[i]->GetAngle();
      const auto v = static_cast<float>(commanded_speed_mps[i]);
      bodies[i]->SetLinearVelocity(b2Vec2(v * std::cos(angle), v * std::sin(angle)));
      bodies[i]->SetAngularVelocity(static_cast<float>(commanded_turn_radps[i]));
    }
    state.world->Step(static_cast<float>(dt), sc.timing.velocity_iterations,
                      sc.timing.position_iterations);
  }
  state.physics_wall_s +=
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

void halt(WorldState& state, int i) {
  state.commanded_speed_mps[i] = state.commanded_turn_radps[i] = 0;
  state.target_speed_mps[i] = state.target_turn_radps[i] = 0;
  b2Body* body = state.bodies[i];
  body->SetLinearVelocity(b2Vec2(0, 0));
  body->SetAngularVelocity(0);
  body->SetType(b2_staticBody);
  if (state.robots[i].docked) state.robots[i].docked = false, state.docked_at[i] = -1;
}

}  // namespace endoswarm::sim
