// The finite-state-machine baseline: explicit states and transitions where the
// neural-endocrine controller has hormones, networks and stimulated patterns.
#include "endoswarm/controller/fsm.hpp"

#include <algorithm>
#include <cmath>

#include "endoswarm/controller/behaviours.hpp"
#include "endoswarm/controller/glands.hpp"
#include "endoswarm/controller/params.hpp"

namespace endoswarm::controller {
namespace {

// Sonar range under which search turns away from the nearer echo, metres
// (the obstacle gland's range in default.json is 1.5 m; 0.6 m keeps the FSM
// from shying away from the bin ring it must pass through).
constexpr double avoid_m = 0.6;
// Turn command of that avoidance, fraction of the maximum wheel speed.
constexpr double avoid_turn = 0.5;
// Seconds a target may stay out of sight before the state gives up on it.
constexpr double lost_s = 2.0;
// Seconds of wandering after giving up, so the robot does not lock onto the same target.
constexpr double ignore_after_abandon_s = 3.0;
// A target farther than this is approached with sonar avoidance blended in, metres.
constexpr double avoid_while_far_m = 1.0;

std::size_t index(Behaviour b) {
  return static_cast<std::size_t>(b);
}

}  // namespace

std::string_view fsm_state_name(FsmState state) noexcept {
  switch (state) {
    case FsmState::search:
      return "search";
    case FsmState::approach_rubbish:
      return "approach_rubbish";
    case FsmState::grasp:
      return "grasp";
    case FsmState::go_to_bin:
      return "go_to_bin";
    case FsmState::drop:
      return "drop";
    case FsmState::seek_charger:
      return "seek_charger";
    case FsmState::dock:
      return "dock";
    case FsmState::charge:
      return "charge";
  }
  return "unknown";
}

FsmController::FsmController(std::shared_ptr<const Params> params, BodyLimits limits,
                             std::uint64_t seed)
    : params_(params ? std::move(params) : default_params()), limits_(limits), rng_(seed) {
  snapshot_.gland_count = 0;
}

void FsmController::enter(FsmState next) {
  state_ = next;
  state_s_ = 0.0;
  unseen_s_ = 0.0;
}

void FsmController::wander(const Perception& p, double& left, double& right) {
  const WanderParams& w = params_->wander;
  const double nearest = std::min(p.sonar_left_m, p.sonar_right_m);
  if (nearest < avoid_m) {
    // Turn away from the nearer echo; keep the direction until clear, so a
    // robot facing a wall squarely does not dither.
    if (!avoiding_) avoid_sign_ = p.sonar_left_m < p.sonar_right_m ? -1.0 : 1.0;
    avoiding_ = true;
    const double forward = w.forward_fraction * std::clamp(nearest / avoid_m - 0.5, 0.0, 1.0);
    left = forward - avoid_sign_ * avoid_turn;
    right = forward + avoid_sign_ * avoid_turn;
    snapshot_.behaviour_output[index(Behaviour::obstacle_avoid)] = {
        left * limits_.max_wheel_speed_mps, right * limits_.max_wheel_speed_mps};
    return;
  }
  avoiding_ = false;
  // Random-walk turn, as the neural-endocrine wander without hormone damping.
  const double jitter = w.turn_jitter_fraction * (2.0 * uniform01(rng_) - 1.0);
  wander_turn_ = std::clamp(wander_turn_ + jitter, -w.turn_max_fraction, w.turn_max_fraction);
  left = w.forward_fraction - wander_turn_;
  right = w.forward_fraction + wander_turn_;
  snapshot_.behaviour_output[index(Behaviour::wander)] = {left * limits_.max_wheel_speed_mps,
                                                          right * limits_.max_wheel_speed_mps};
}

void FsmController::steer_to(double bearing_rad, double distance_m, const Perception& p,
                             double& left, double& right) const {
  const double nearest = std::min(p.sonar_left_m, p.sonar_right_m);
  const WheelFractions w = approach(params_->approach, bearing_rad, distance_m, nearest);
  left = w.left;
  right = w.right;
  if (distance_m > avoid_while_far_m && nearest < avoid_m) {
    const double sign = p.sonar_left_m < p.sonar_right_m ? -1.0 : 1.0;
    const double turn = avoid_turn * (1.0 - nearest / avoid_m);
    left -= sign * turn;
    right += sign * turn;
  }
}

Action FsmController::tick(const Perception& p) {
  const double dt = limits_.tick_s;
  state_s_ += dt;
  ignore_s_ = std::max(0.0, ignore_s_ - dt);
  snapshot_.ended_fap = Fap::none;
  snapshot_.ended_success = false;
  snapshot_.behaviour_output = {};

  Action action;
  const Blob* bin = nearest_blob(p, BlobKind::bin);
  action.beacon_on = bin != nullptr;  // the same reflex: the beacon is lit while the bin is seen
  snapshot_.beacon_on = action.beacon_on;
  const Blob* rubbish = nearest_blob(p, BlobKind::rubbish);
  const Blob* charger = nearest_blob(p, BlobKind::charger);
  const Blob* beacon = nearest_blob(p, BlobKind::beacon);
  const RechargeParams& rc = params_->recharge;

  auto end_pattern = [&](Fap fap, bool success) {
    snapshot_.ended_fap = fap;
    snapshot_.ended_success = success;
  };
  auto abandon = [&] {
    ignore_s_ = ignore_after_abandon_s;
    enter(FsmState::search);
  };
  // An attempt in reach succeeds with the pattern's probability, as in the neural-endocrine FAPs.
  auto in_reach = [](const Blob* target, const FapParams& f) {
    return target && target->distance_m <= f.act_m &&
           std::abs(target->bearing_rad) <= f.act_bearing_rad;
  };

  // Low battery overrides foraging (unless already on the way, docking or docked).
  const bool recharging =
      state_ == FsmState::seek_charger || state_ == FsmState::dock || state_ == FsmState::charge;
  const bool waiting = state_ == FsmState::grasp || state_ == FsmState::drop;
  if (!recharging && !waiting && !p.docked && p.battery_fraction < rc.below_fraction)
    enter(FsmState::seek_charger);

  // Transitions that depend only on what is seen or held.
  if (state_ == FsmState::search) {
    if (p.carrying)
      enter(FsmState::go_to_bin);
    else if (rubbish && ignore_s_ == 0.0)
      enter(FsmState::approach_rubbish);
  }

  double left = 0.0, right = 0.0;
  switch (state_) {
    case FsmState::search:
      wander(p, left, right);
      break;

    case FsmState::approach_rubbish: {
      if (p.carrying) {
        enter(FsmState::go_to_bin);
        break;
      }
      unseen_s_ = rubbish ? 0.0 : unseen_s_ + dt;
      if (!rubbish) {
        if (unseen_s_ > lost_s) abandon();
        wander(p, left, right);
        break;
      }
      if (state_s_ > params_->pickup.timeout_s) {
        end_pattern(Fap::pickup, false);
        abandon();
        break;
      }
      if (in_reach(rubbish, params_->pickup)) {
        if (uniform01(rng_) >= params_->pickup.success_probability) {
          end_pattern(Fap::pickup, false);
          abandon();
          break;
        }
        action.gripper = GripperCommand::close;
        enter(FsmState::grasp);
        break;
      }
      steer_to(rubbish->bearing_rad, rubbish->distance_m, p, left, right);
      snapshot_.behaviour_output[index(Behaviour::seek_rubbish)] = {
          left * limits_.max_wheel_speed_mps, right * limits_.max_wheel_speed_mps};
      break;
    }

    case FsmState::grasp:
      if (p.carrying || p.last_gripper == AttemptOutcome::succeeded) {
        end_pattern(Fap::pickup, true);
        enter(FsmState::go_to_bin);
      } else if (p.last_gripper == AttemptOutcome::failed || state_s_ > params_->pickup.timeout_s) {
        end_pattern(Fap::pickup, false);
        abandon();
      }
      break;

    case FsmState::go_to_bin: {
      if (!p.carrying) {
        enter(FsmState::search);
        break;
      }
      if (in_reach(bin, params_->drop)) {
        if (uniform01(rng_) >= params_->drop.success_probability) {
          end_pattern(Fap::drop, false);
          break;  // stay: the next tick tries again, as a re-stimulated pattern would
        }
        action.gripper = GripperCommand::open;
        enter(FsmState::drop);
        break;
      }
      const Blob* target = bin ? bin : beacon;
      if (!target) {
        wander(p, left, right);
        break;
      }
      steer_to(target->bearing_rad, target->distance_m, p, left, right);
      snapshot_.behaviour_output[index(Behaviour::seek_bin)] = {
          left * limits_.max_wheel_speed_mps, right * limits_.max_wheel_speed_mps};
      break;
    }

    case FsmState::drop:
      if (!p.carrying || p.last_gripper == AttemptOutcome::succeeded) {
        end_pattern(Fap::drop, true);
        enter(FsmState::search);
      } else if (p.last_gripper == AttemptOutcome::failed || state_s_ > params_->drop.timeout_s) {
        end_pattern(Fap::drop, false);
        enter(FsmState::go_to_bin);
      }
      break;

    case FsmState::seek_charger: {
      if (p.docked) {
        enter(FsmState::charge);
        break;
      }
      if (!charger) {
        wander(p, left, right);
        break;
      }
      if (in_reach(charger, rc.fap)) {
        if (uniform01(rng_) >= rc.fap.success_probability) {
          end_pattern(Fap::recharge, false);
          break;
        }
        action.dock = true;
        enter(FsmState::dock);
        break;
      }
      steer_to(charger->bearing_rad, charger->distance_m, p, left, right);
      snapshot_.behaviour_output[index(Behaviour::seek_power)] = {
          left * limits_.max_wheel_speed_mps, right * limits_.max_wheel_speed_mps};
      break;
    }

    case FsmState::dock:
      if (p.docked || p.last_dock == AttemptOutcome::succeeded) {
        enter(FsmState::charge);
      } else if (p.last_dock == AttemptOutcome::failed || state_s_ > rc.fap.timeout_s) {
        end_pattern(Fap::recharge, false);
        enter(FsmState::seek_charger);
      }
      break;

    case FsmState::charge:
      if (p.battery_fraction >= rc.full_fraction) {
        action.undock = true;
        end_pattern(Fap::recharge, true);
        enter(p.carrying ? FsmState::go_to_bin : FsmState::search);
      } else if (!p.docked) {
        end_pattern(Fap::recharge, false);
        enter(FsmState::seek_charger);
      }
      break;
  }

  // The state, as the fixed action pattern a trace or frame shows.
  switch (state_) {
    case FsmState::approach_rubbish:
    case FsmState::grasp:
      snapshot_.active_fap = Fap::pickup;
      break;
    case FsmState::drop:
      snapshot_.active_fap = Fap::drop;
      break;
    case FsmState::dock:
    case FsmState::charge:
      snapshot_.active_fap = Fap::recharge;
      break;
    default:
      snapshot_.active_fap = Fap::none;
  }
  const double max = limits_.max_wheel_speed_mps;
  action.left_wheel_mps = std::clamp(left * max, -max, max);
  action.right_wheel_mps = std::clamp(right * max, -max, max);
  return action;
}

}  // namespace endoswarm::controller
