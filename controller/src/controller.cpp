// One robot's control tick: glands, the signal-bin reflex, the fixed action
// patterns and the summed taxis networks plus wander (section 3.2.2).
#include "endoswarm/controller/controller.hpp"

#include <algorithm>
#include <cmath>
#include <span>

#include "endoswarm/controller/behaviours.hpp"
#include "endoswarm/controller/glands.hpp"
#include "endoswarm/controller/network.hpp"
#include "endoswarm/controller/params.hpp"

namespace endoswarm::controller {
namespace {

constexpr std::size_t max_network_inputs = 16;

Behaviour taxis_behaviour(Taxis taxis) {
  switch (taxis) {
    case Taxis::obstacle_avoid:
      return Behaviour::obstacle_avoid;
    case Taxis::separation:
      return Behaviour::separation;
    case Taxis::cohesion:
      return Behaviour::cohesion;
    case Taxis::seek_rubbish:
      return Behaviour::seek_rubbish;
    case Taxis::seek_power:
      return Behaviour::seek_power;
    case Taxis::seek_bin:
      return Behaviour::seek_bin;
  }
  return Behaviour::wander;
}

Behaviour fap_behaviour(Fap fap) {
  switch (fap) {
    case Fap::pickup:
      return Behaviour::pickup_rubbish;
    case Fap::drop:
      return Behaviour::drop_rubbish;
    case Fap::recharge:
      return Behaviour::recharge;
    case Fap::none:
      break;
  }
  return Behaviour::wander;
}

}  // namespace

Controller::Controller(std::shared_ptr<const Params> params, BodyLimits limits, std::uint64_t seed)
    : params_(params ? std::move(params) : default_params()), limits_(limits), rng_(seed) {
  std::size_t scratch = 0;
  for (const auto& taxis : params_->taxes)
    scratch = std::max(scratch, network_scratch_size(taxis.network, params_->glands.size()));
  scratch_.assign(scratch, 0.0);
  snapshot_.gland_count = std::min(params_->glands.size(), max_glands);
}

void Controller::update_glands(const Perception& p, const NearestBlobs& nearest) {
  const InternalState state{seconds_since_pickup_};
  for (std::size_t g = 0; g < snapshot_.gland_count; ++g) {
    const GlandParams& gland = params_->glands[g];
    const double a = gland_activation(gland.activation, p, nearest, state);
    // Ablation "hormone modulation disabled": c_g is held constant whatever a_g is.
    concentration_[g] = params_->ablation.constant_hormones
                            ? params_->ablation.constant_concentration[g]
                            : next_concentration(gland, concentration_[g], a);
    snapshot_.activation[g] = a;
    snapshot_.concentration[g] = concentration_[g];
  }
}

void Controller::start_fap_if_stimulated(const Perception& p, const NearestBlobs& nearest) {
  const auto start = [&](Fap fap, const Blob& target) {
    fap_ = fap;
    fap_phase_ = FapPhase::approach;
    fap_elapsed_s_ = 0.0;
    fap_bearing_rad_ = target.bearing_rad;
    fap_distance_m_ = target.distance_m;
  };
  if (p.docked) return;
  const auto resting = [&](Fap fap) { return refractory_s_[static_cast<std::size_t>(fap)] > 0.0; };
  const AblationParams& off = params_->ablation;
  if (!off.is_disabled(Behaviour::recharge) &&
      p.battery_fraction < params_->recharge.below_fraction && !resting(Fap::recharge)) {
    const Blob* charger = nearest[BlobKind::charger];
    if (charger && charger->distance_m <= params_->recharge.fap.trigger_m) {
      start(Fap::recharge, *charger);
      return;
    }
  }
  if (p.carrying) {
    const Blob* bin = nearest[BlobKind::bin];
    if (bin && bin->distance_m <= params_->drop.trigger_m && !resting(Fap::drop) &&
        !off.is_disabled(Behaviour::drop_rubbish))
      start(Fap::drop, *bin);
    return;
  }
  if (off.is_disabled(Behaviour::pickup_rubbish)) return;
  const Blob* rubbish = nearest[BlobKind::rubbish];
  if (rubbish && rubbish->distance_m <= params_->pickup.trigger_m && !resting(Fap::pickup))
    start(Fap::pickup, *rubbish);
}

void Controller::start_turn_in_place(double seconds, bool varied) {
  restless_sign_ = uniform01(rng_) < 0.5 ? -1.0 : 1.0;
  restless_left_s_ = varied ? seconds * (0.5 + uniform01(rng_)) : seconds;
}

void Controller::start_look_around() {
  // Look around: with a piece in the gripper, wander turns in place (as when
  // restless) until the bin is in view, at most look_around_s.
  blind_carry_s_ = 0.0;
  if (params_->wander.look_around_s <= 0.0) return;
  start_turn_in_place(params_->wander.look_around_s, false);
  looking_around_ = true;
}

void Controller::end_fap(bool success) {
  snapshot_.ended_fap = fap_;
  snapshot_.ended_success = success;
  if (fap_ == Fap::pickup && success) {
    seconds_since_pickup_ = 0.0;
    start_look_around();
  }
  const FapParams& fap = active_fap_params();
  if (success && fap.turn_after_s > 0.0) start_turn_in_place(fap.turn_after_s, false);
  if (!success) refractory_s_[static_cast<std::size_t>(fap_)] = fap.refractory_s;
  fap_ = Fap::none;
  fap_phase_ = FapPhase::approach;
}

const FapParams& Controller::active_fap_params() const noexcept {
  return fap_ == Fap::pickup ? params_->pickup
         : fap_ == Fap::drop ? params_->drop
                             : params_->recharge.fap;
}

bool Controller::step_fap(const Perception& p, const NearestBlobs& nearest, Action& action,
                          MotorOutput& motor) {
  const FapParams& fap = active_fap_params();
  fap_elapsed_s_ += limits_.tick_s;
  motor = {};

  // Waiting for the body to report the grip, drop or dock attempted last tick.
  if (fap_phase_ == FapPhase::awaiting_outcome) {
    const AttemptOutcome outcome = fap_ == Fap::recharge ? p.last_dock : p.last_gripper;
    bool done = false;
    bool success = false;
    if (fap_ == Fap::pickup) {
      done = outcome != AttemptOutcome::none || p.carrying;
      success = p.carrying || outcome == AttemptOutcome::succeeded;
    } else if (fap_ == Fap::drop) {
      done = outcome != AttemptOutcome::none || !p.carrying;
      success = !p.carrying || outcome == AttemptOutcome::succeeded;
    } else {
      if (outcome == AttemptOutcome::succeeded || p.docked) {
        fap_phase_ = FapPhase::charging;
      } else if (outcome == AttemptOutcome::failed) {
        done = true;
      }
    }
    if (done) {
      end_fap(success);
      return false;
    }
    if (fap_phase_ != FapPhase::charging) {
      if (fap_elapsed_s_ > fap.timeout_s) {
        end_fap(false);
        return false;
      }
      return true;
    }
  }

  // Docked: stay still until full, then undock and end as succeeded.
  if (fap_phase_ == FapPhase::charging) {
    if (p.battery_fraction >= params_->recharge.full_fraction) {
      action.undock = true;
      end_fap(true);
      return false;
    }
    if (!p.docked) {
      end_fap(false);
      return false;
    }
    return true;
  }

  if (fap_elapsed_s_ > fap.timeout_s) {
    end_fap(false);
    return false;
  }
  // Approach: follow the nearest target of the pattern's kind, or its last sighting.
  const BlobKind kind = fap_ == Fap::pickup ? BlobKind::rubbish
                        : fap_ == Fap::drop ? BlobKind::bin
                                            : BlobKind::charger;
  const Blob* target = nearest[kind];
  if (target) {
    fap_bearing_rad_ = target->bearing_rad;
    fap_distance_m_ = target->distance_m;
  }
  if (target && target->distance_m <= fap.act_m &&
      std::abs(target->bearing_rad) <= fap.act_bearing_rad) {
    // In reach: the attempt itself succeeds with the pattern's probability.
    if (uniform01(rng_) >= fap.success_probability) {
      end_fap(false);
      return false;
    }
    if (fap_ == Fap::pickup) action.gripper = GripperCommand::close;
    if (fap_ == Fap::drop) action.gripper = GripperCommand::open;
    if (fap_ == Fap::recharge) action.dock = true;
    fap_phase_ = FapPhase::awaiting_outcome;
    return true;
  }
  // A robot in view nearer the target: wait (motor stays zero), do not push past it.
  if (target && robot_nearer_target(p, *target, params_->approach.yield_m)) return true;
  const WheelFractions w = approach(params_->approach, fap_bearing_rad_, fap_distance_m_,
                                    std::min(p.sonar_left_m, p.sonar_right_m));
  motor = {w.left * limits_.max_wheel_speed_mps, w.right * limits_.max_wheel_speed_mps};
  return true;
}

MotorOutput Controller::run_networks(const Perception& p, const NearestBlobs& nearest) {
  std::array<double, max_network_inputs> inputs{};
  std::array<double, network_output_count> outputs{};
  const std::span<const double> concentrations(concentration_.data(), snapshot_.gland_count);
  // Wander first, then the taxes in behaviour order: the sum is formed in enum order.
  double total = 0.0;
  for (std::size_t g = 0; g < snapshot_.gland_count; ++g) total += concentration_[g];
  const WheelFractions w = wander(params_->wander, total, wander_turn_, rng_);
  MotorOutput& wander_out = snapshot_.behaviour_output[index_of(Behaviour::wander)];
  wander_out = {w.left * limits_.max_wheel_speed_mps, w.right * limits_.max_wheel_speed_mps};
  const AblationParams& off = params_->ablation;
  if (off.is_disabled(Behaviour::wander)) wander_out = {};
  MotorOutput sum = wander_out;
  for (std::size_t t = 0; t < taxis_count; ++t) {
    const auto taxis = static_cast<Taxis>(t);
    const TaxisParams& tp = params_->taxes[t];
    MotorOutput& out = snapshot_.behaviour_output[index_of(taxis_behaviour(taxis))];
    out = {};
    if (off.is_disabled(taxis_behaviour(taxis))) continue;
    bool stimulated =
        taxis_inputs(taxis, p, nearest, tp.range_m, std::span(inputs).first(tp.network.inputs));
    if (taxis == Taxis::obstacle_avoid && tp.echo_hold > 0.0) {
      // Hold each echo for a few ticks: a narrow sonar ray loses an oblique obstacle quickly.
      for (std::size_t side = 0; side < 2; ++side) {
        const double now = stimulated ? inputs[side] : 0.0;
        double held = std::max(now, tp.echo_hold * held_echo_[side]);
        if (held < 1e-3) held = 0.0;
        held_echo_[side] = held;
        inputs[side] = held;
      }
      stimulated = held_echo_[0] > 0.0 || held_echo_[1] > 0.0;
    }
    if (!stimulated) continue;
    evaluate_network(tp.network, std::span(inputs).first(tp.network.inputs), concentrations,
                     scratch_, outputs);
    out = {outputs[0] * limits_.max_wheel_speed_mps, outputs[1] * limits_.max_wheel_speed_mps};
    sum.left_mps += out.left_mps;
    sum.right_mps += out.right_mps;
  }
  return sum;
}

Action Controller::tick(const Perception& p) {
  snapshot_.ended_fap = Fap::none;
  snapshot_.ended_success = false;
  seconds_since_pickup_ += limits_.tick_s;
  for (double& rest : refractory_s_) rest = std::max(0.0, rest - limits_.tick_s);
  const NearestBlobs nearest = nearest_blobs(p);
  update_glands(p, nearest);

  Action action;
  // Reflex: the beacon is lit exactly while the bin is in sight.
  action.beacon_on =
      !params_->ablation.is_disabled(Behaviour::signal_bin) && nearest[BlobKind::bin] != nullptr;
  snapshot_.beacon_on = action.beacon_on;

  // The networks and wander always compute their suggestion (kept in the snapshot).
  MotorOutput motor = run_networks(p, nearest);

  for (Fap f : {Fap::pickup, Fap::drop, Fap::recharge})
    snapshot_.behaviour_output[index_of(fap_behaviour(f))] = {};
  if (fap_ == Fap::none) start_fap_if_stimulated(p, nearest);
  if (fap_ != Fap::none) {
    const Fap running = fap_;
    MotorOutput fap_motor{};
    if (step_fap(p, nearest, action, fap_motor)) {
      // An active pattern inhibits every other motor command.
      motor = fap_motor;
      snapshot_.behaviour_output[index_of(fap_behaviour(running))] = fap_motor;
    }
  }
  snapshot_.active_fap = fap_;

  const double max = limits_.max_wheel_speed_mps;
  const bool free_to_wander = fap_ == Fap::none && !p.docked;
  // Only the bin itself ends a look or resets the blind count. A lit beacon
  // used to do both: seen mid-turn it stopped the turn short of a bin in view
  // through its walls, and signalling then cost the swarm rubbish
  // (docs/model.md, "Look around").
  const bool bin_in_view = nearest[BlobKind::bin] != nullptr;
  if (looking_around_ && bin_in_view) restless_left_s_ = 0.0;  // found what it looked for
  if (!free_to_wander) restless_left_s_ = 0.0;
  if (restless_left_s_ == 0.0) looking_around_ = false;
  // Carrying with the bin out of view for look_around_every_s: look again.
  const double every_s = params_->wander.look_around_every_s;
  if (p.carrying && free_to_wander && !bin_in_view && restless_left_s_ == 0.0 && every_s > 0.0) {
    blind_carry_s_ += limits_.tick_s;
    if (blind_carry_s_ >= every_s) start_look_around();
  } else if (!p.carrying || bin_in_view) {
    blind_carry_s_ = 0.0;
  }
  if (restless_left_s_ > 0.0 && !params_->ablation.is_disabled(Behaviour::wander)) {
    // Restless: a short turn in place that overrides the summed networks, so
    // that no balance of taxes can hold it (a spin merely added to the sum was
    // cancelled by obstacle avoid's turn, facing an arena corner, for good).
    const double spin = restless_sign_ * params_->wander.restless_turn_fraction * max;
    motor = {-spin, spin};
    snapshot_.behaviour_output[index_of(Behaviour::wander)] = motor;
    restless_left_s_ = std::max(0.0, restless_left_s_ - limits_.tick_s);
  }
  if (!std::isfinite(motor.left_mps) || !std::isfinite(motor.right_mps)) motor = {};
  action.left_wheel_mps = std::clamp(motor.left_mps, -max, max);
  action.right_wheel_mps = std::clamp(motor.right_mps, -max, max);

  // Standing still (networks driving, forward under still_fraction of max) for restless_s
  // makes wander restless: a turn of restless_turn_s x [0.5, 1.5) in a random direction.
  const double forward = 0.5 * (action.left_wheel_mps + action.right_wheel_mps);
  if (free_to_wander && restless_left_s_ == 0.0 &&
      std::abs(forward) < params_->wander.still_fraction * max) {
    still_s_ += limits_.tick_s;
    const WanderParams& w = params_->wander;
    if (w.restless_s > 0.0 && still_s_ >= w.restless_s) {
      start_turn_in_place(w.restless_turn_s, true);
      still_s_ = 0.0;
    }
  } else {
    still_s_ = 0.0;
  }
  return action;
}

}  // namespace endoswarm::controller
