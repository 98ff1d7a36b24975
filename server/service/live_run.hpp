// Wires the live hub into the service: the worker's run executor with the hub's
// observer attached to every run (frames are built only while someone watches),
// and the hub's look-ups of stored runs and experiments through the API.
#pragma once

#include <memory>

#include "service/api.hpp"
#include "service/run_executor.hpp"
#include "service/ws_hub.hpp"

namespace endoswarm::service {

/// simulation_executor() with the hub observing every run: the hub learns when a
/// run starts (lifecycle), gets its world, frames while watched, events and
/// progress, and its final state when it ends.
RunExecutor live_simulation_executor(std::shared_ptr<LiveHub> hub);

/// Lets the hub answer subscriptions to queued and finished runs and to
/// experiments from the API's GET /api/runs/{id} and /api/experiments/{id}.
void connect_hub_to_api(LiveHub& hub, Api& api);

}  // namespace endoswarm::service
