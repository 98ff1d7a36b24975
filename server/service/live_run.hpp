// Wires the live hub into the service: the worker's run executor with the hub's
// observer attached to every run (frames are built only while someone watches),
// and the hub's look-ups of stored runs and experiments through the views.
#pragma once

#include <memory>

#include "service/run_executor.hpp"
#include "service/worker_pool.hpp"
#include "service/ws_hub.hpp"
#include "store/store.hpp"

namespace endoswarm::service {

/// simulation_executor() with the hub observing every run: the hub learns when a
/// run starts (lifecycle), gets its world, frames while watched, events and
/// progress, and its final state when it ends: the run as the hub's run
/// look-up (connect_hub_to_views) reads it once the outcome is committed.
RunExecutor live_simulation_executor(std::shared_ptr<LiveHub> hub);

/// Lets the hub answer subscriptions to queued and finished runs and to
/// experiments with the documents of GET /api/runs/{id} and
/// /api/experiments/{id}, rendered by the views from the store.
void connect_hub_to_views(LiveHub& hub, store::Store& store, const WorkerPool& workers);

}  // namespace endoswarm::service
