// Crashes (crashes.hpp): the contact listener, stuck detection, the crash policy.
#include "crashes.hpp"

#include <box2d/box2d.h>

#include <algorithm>
#include <memory>

#include "drive.hpp"

namespace endoswarm::sim {
namespace {

// Contacts of robots with anything solid, collected during Box2D's Step.
class ContactRecorder : public b2ContactListener {
 public:
  explicit ContactRecorder(std::vector<int>& begun) : begun_(begun) {}
  void BeginContact(b2Contact* contact) override {
    const std::uintptr_t a = contact->GetFixtureA()->GetUserData().pointer;
    const std::uintptr_t b = contact->GetFixtureB()->GetUserData().pointer;
    if (fixture_kind(a) == FixtureKind::robot) begun_.push_back(fixture_index(a));
    if (fixture_kind(b) == FixtureKind::robot) begun_.push_back(fixture_index(b));
  }

 private:
  std::vector<int>& begun_;
};

}  // namespace

void listen_for_contacts(WorldState& state) {
  state.contact_listener = std::make_unique<ContactRecorder>(state.contacts_begun);
  state.world->SetContactListener(state.contact_listener.get());
}

bool touching(const WorldState& state, int i) {
  for (const b2ContactEdge* e = state.bodies[i]->GetContactList(); e; e = e->next)
    if (e->contact->IsTouching()) return true;
  return false;
}

void handle_crashes(WorldState& state, std::vector<Event>& events, double t) {
  const Scenario& sc = state.sc;
  auto& robots = state.robots;
  auto& crashed = state.contacts_begun;  // the contacts begun, then the crashes among them
  std::sort(crashed.begin(), crashed.end());
  crashed.erase(std::unique(crashed.begin(), crashed.end()), crashed.end());
  for (const int i : crashed) ++robots[i].contacts;
  if (sc.crash_stuck_s > 0) {
    // A contact is a crash only once the robot has pushed into it for stuck_s:
    // it could not steer out (as a Pioneer stalled in Stage stays stalled). A
    // robot that commands no motion is not stalled, whoever touches it: one
    // that waits, or is docked, does not crash when another drives into it.
    crashed.clear();
    for (std::size_t i = 0; i < robots.size(); ++i) {
      auto& r = robots[i];
      const bool pushing = state.target_speed_mps[i] != 0.0 || state.target_turn_radps[i] != 0.0;
      if (stopped(r) || r.stalled_until_s > t || !pushing) {
        r.contact_s = 0;
        continue;
      }
      r.contact_s = touching(state, static_cast<int>(i)) ? r.contact_s + sc.timing.tick_s : 0.0;
      if (r.contact_s >= sc.crash_stuck_s - 1e-9) crashed.push_back(static_cast<int>(i));
    }
  }
  for (const int i : crashed) {
    auto& r = robots[i];
    if (r.crashed || r.stalled_until_s > t) continue;
    r.contact_s = 0;
    ++r.crashes;
    events.push_back({t, i, EventKind::crash, true});
    if (sc.crash_policy == CrashPolicy::disable) {
      r.crashed = true;
      halt(state, i);
    } else {
      r.stalled_until_s = t + sc.crash_stall_s;
      state.commanded_speed_mps[i] = state.commanded_turn_radps[i] = 0;
      state.target_speed_mps[i] = state.target_turn_radps[i] = 0;
    }
  }
  crashed.clear();
}

}  // namespace endoswarm::sim
