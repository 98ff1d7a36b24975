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

// Sonar range under which an echo steers the robot away, metres: about four
// seconds of cruising, so the turn has room to clear a corner of the bin ring
// before the body touches it (the front sonars do not see what is beside the
// robot). The obstacle gland's range in default.json is 1.5 m.
constexpr double avoid_m = 1.2;
// Turn command of that avoidance at its strongest, fraction of the maximum wheel speed.
constexpr double avoid_turn = 0.5;
// Nearness (1 - echo / avoid_m) at which the avoidance turn reaches avoid_turn
// and the forward drive has stopped: from an echo at a third of avoid_m the
// robot only turns in place.
constexpr double avoid_full_nearness = 0.67;
// Forward drive while steering to a target beyond the final approach, fraction
// of the maximum wheel speed (the patterns' approach, approach.speed_fraction, is for
// the last stretch).
constexpr double cruise_fraction = 0.6;
// Turn per radian of bearing while cruising, and its limit (fractions).
constexpr double cruise_turn_gain = 0.6;
constexpr double cruise_turn_max = 0.4;
// An echo within this of a target's distance is the target or what stands
// behind it (the bin's walls round its mark, a wall behind a piece), not an
// obstacle on the way, metres.
constexpr double target_clearance_m = 0.5;
// Fraction of an echo's nearness kept from one tick to the next (about half a
// second; 0.9, obstacle avoid's, made five robots collect 13.5 instead of 18 on
// seed 1, shying from the doorway; 0.7 crashed more).
constexpr double echo_hold = 0.8;
// A robot in view nearer than this is avoided as an echo would be, metres
// (centre to centre; two bodies touch from about 0.4 m): the sonars miss a
// robot between their rays or crossing from the side, and most crashes of five
// robots were two robots meeting near the bin's doorway.
constexpr double robot_avoid_m = 1.2;
// Seconds a target may stay out of sight before the state gives up on it.
constexpr double lost_s = 2.0;
// Seconds of wandering after giving up, so the robot does not lock onto the same target.
constexpr double ignore_after_abandon_s = 3.0;

}  // namespace

std::string_view fsm_state_name(FsmState state) noexcept {
  switch (state) {
    case FsmState::search:
      return "search";
    case FsmState::approach_rubbish:
      return "approach_rubbish";
    case FsmState::grasp:
      return "grasp";
    case FsmState::look_around:
      return "look_around";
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

bool FsmController::avoid(const Perception& p, double ignore_beyond_m, bool robots,
                          double& forward, double& turn) {
  const double limit = std::min(avoid_m, ignore_beyond_m);
  const auto nearness = [&](double echo_m) { return echo_m < limit ? 1.0 - echo_m / avoid_m : 0.0; };
  // Each echo is held a while, decaying by echo_hold a tick (as obstacle
  // avoid's echo_hold): a narrow ray loses an oblique obstacle that the robot
  // then passes beside, and wander must not turn straight back into it.
  held_echo_[0] = std::max(nearness(p.sonar_left_m), held_echo_[0]);
  held_echo_[1] = std::max(nearness(p.sonar_right_m), held_echo_[1]);
  double near_left = held_echo_[0], near_right = held_echo_[1];
  for (std::size_t b = 0; robots && b < p.blob_count; ++b) {
    const Blob& other = p.blobs[b];
    // Whatever the target (a lit beacon is a robot), a robot this near is in the way.
    if (other.kind != BlobKind::robot || other.distance_m >= robot_avoid_m) continue;
    double& side = other.bearing_rad > 0.0 ? near_left : near_right;
    side = std::max(side, 1.0 - other.distance_m / robot_avoid_m);
  }
  const double near = std::max(near_left, near_right);
  if (near <= 0.0) {
    avoiding_ = false;
    return false;
  }
  // Turn away from the nearer echo; keep the direction until clear, so a robot
  // facing a wall squarely (or a corner, echoes swapping) does not dither.
  if (!avoiding_) avoid_sign_ = near_left > near_right ? -1.0 : 1.0;
  avoiding_ = true;
  const double strength = std::min(1.0, near / avoid_full_nearness);
  forward *= 1.0 - strength;
  turn = (1.0 - strength) * turn + strength * avoid_sign_ * avoid_turn;
  return true;
}

void FsmController::wander(const Perception& p, double& left, double& right) {
  const WanderParams& w = params_->wander;
  // Random-walk turn, as the neural-endocrine wander without hormone damping.
  const double jitter = w.turn_jitter_fraction * (2.0 * uniform01(rng_) - 1.0);
  wander_turn_ = std::clamp(wander_turn_ + jitter, -w.turn_max_fraction, w.turn_max_fraction);
  double forward = w.forward_fraction, turn = wander_turn_;
  const bool avoiding = avoid(p, p.sonar_max_m, true, forward, turn);
  left = forward - turn;
  right = forward + turn;
  snapshot_.behaviour_output[index_of(avoiding ? Behaviour::obstacle_avoid : Behaviour::wander)] = {
      left * limits_.max_wheel_speed_mps, right * limits_.max_wheel_speed_mps};
}

void FsmController::steer_to(const Blob& target, double final_m, const Perception& p,
                             double& left, double& right) {
  if (target.distance_m <= final_m) {
    // The last stretch as the patterns do it: wait for a robot nearer the
    // target, else the approach movement (slow, stopping short of an echo),
    // still turning from an echo well short of the target (a doorpost when the
    // bin is approached at a slant).
    if (robot_nearer_target(p, target, params_->approach.yield_m)) {
      avoiding_ = false;
      left = right = 0.0;
      return;
    }
    const WheelFractions w = approach(params_->approach, target.bearing_rad, target.distance_m,
                                      std::min(p.sonar_left_m, p.sonar_right_m));
    double forward = 0.5 * (w.left + w.right), turn = 0.5 * (w.right - w.left);
    avoid(p, target.distance_m - target_clearance_m, false, forward, turn);
    left = forward - turn;
    right = forward + turn;
    return;
  }
  const double facing = std::max(0.0, std::cos(target.bearing_rad));
  double forward = cruise_fraction * facing * facing;
  double turn = std::clamp(cruise_turn_gain * target.bearing_rad, -cruise_turn_max, cruise_turn_max);
  avoid(p, target.distance_m - target_clearance_m, true, forward, turn);
  left = forward - turn;
  right = forward + turn;
}

Action FsmController::tick(const Perception& p) {
  const double dt = limits_.tick_s;
  state_s_ += dt;
  ignore_s_ = std::max(0.0, ignore_s_ - dt);
  for (double& held : held_echo_) held = held * echo_hold < 1e-3 ? 0.0 : held * echo_hold;
  snapshot_.ended_fap = Fap::none;
  snapshot_.ended_success = false;
  snapshot_.behaviour_output = {};

  Action action;
  const NearestBlobs nearest = nearest_blobs(p);
  const Blob* bin = nearest[BlobKind::bin];
  action.beacon_on = bin != nullptr;  // the same reflex: the beacon is lit while the bin is seen
  snapshot_.beacon_on = action.beacon_on;
  const Blob* rubbish = nearest[BlobKind::rubbish];
  const Blob* charger = nearest[BlobKind::charger];
  const Blob* beacon = nearest[BlobKind::beacon];
  const RechargeParams& rc = params_->recharge;
  const WanderParams& wp = params_->wander;

  auto end_pattern = [&](Fap fap, bool success) {
    snapshot_.ended_fap = fap;
    snapshot_.ended_success = success;
  };
  auto abandon = [&] {
    ignore_s_ = ignore_after_abandon_s;
    enter(FsmState::search);
  };
  // Carrying: look around first when neither the bin nor a beacon is in view.
  auto carry = [&] {
    blind_s_ = 0.0;
    enter(bin || beacon || wp.look_around_s <= 0.0 ? FsmState::go_to_bin : FsmState::look_around);
    look_sign_ = uniform01(rng_) < 0.5 ? -1.0 : 1.0;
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
      carry();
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
        carry();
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
      steer_to(*rubbish, params_->pickup.trigger_m, p, left, right);
      snapshot_.behaviour_output[index_of(Behaviour::seek_rubbish)] = {
          left * limits_.max_wheel_speed_mps, right * limits_.max_wheel_speed_mps};
      break;
    }

    case FsmState::grasp:
      if (p.carrying || p.last_gripper == AttemptOutcome::succeeded) {
        end_pattern(Fap::pickup, true);
        carry();
      } else if (p.last_gripper == AttemptOutcome::failed || state_s_ > params_->pickup.timeout_s) {
        end_pattern(Fap::pickup, false);
        abandon();
      }
      break;

    case FsmState::look_around:
      // Turn in place, as the neural-endocrine wander's look-around, until the
      // bin or a lit beacon is in view or look_around_s has passed.
      if (!p.carrying) {
        enter(FsmState::search);
      } else if (bin || beacon || state_s_ > wp.look_around_s) {
        blind_s_ = 0.0;
        enter(FsmState::go_to_bin);
      } else {
        left = -look_sign_ * wp.restless_turn_fraction;
        right = look_sign_ * wp.restless_turn_fraction;
        snapshot_.behaviour_output[index_of(Behaviour::wander)] = {
            left * limits_.max_wheel_speed_mps, right * limits_.max_wheel_speed_mps};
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
        // Blind: wander, and look around again every look_around_every_s.
        blind_s_ += dt;
        if (wp.look_around_every_s > 0.0 && blind_s_ >= wp.look_around_every_s) carry();
        wander(p, left, right);
        break;
      }
      blind_s_ = 0.0;
      steer_to(*target, bin ? params_->drop.trigger_m : 0.0, p, left, right);
      snapshot_.behaviour_output[index_of(Behaviour::seek_bin)] = {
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
      steer_to(*charger, rc.fap.trigger_m, p, left, right);
      snapshot_.behaviour_output[index_of(Behaviour::seek_power)] = {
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
        if (p.carrying)
          carry();
        else
          enter(FsmState::search);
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
