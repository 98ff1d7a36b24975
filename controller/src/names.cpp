#include "endoswarm/controller/controller.hpp"

namespace endoswarm::controller {

std::string_view behaviour_name(Behaviour behaviour) noexcept {
  switch (behaviour) {
    case Behaviour::wander:
      return "wander";
    case Behaviour::signal_bin:
      return "signal_bin";
    case Behaviour::obstacle_avoid:
      return "obstacle_avoid";
    case Behaviour::separation:
      return "separation";
    case Behaviour::cohesion:
      return "cohesion";
    case Behaviour::seek_rubbish:
      return "seek_rubbish";
    case Behaviour::seek_power:
      return "seek_power";
    case Behaviour::seek_bin:
      return "seek_bin";
    case Behaviour::pickup_rubbish:
      return "pickup_rubbish";
    case Behaviour::drop_rubbish:
      return "drop_rubbish";
    case Behaviour::recharge:
      return "recharge";
  }
  return "unknown";
}

std::string_view fap_name(Fap fap) noexcept {
  switch (fap) {
    case Fap::none:
      return "networks";
    case Fap::pickup:
      return "pickup";
    case Fap::drop:
      return "drop";
    case Fap::recharge:
      return "recharge";
  }
  return "unknown";
}

}  // namespace endoswarm::controller
