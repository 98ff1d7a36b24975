// The JSON documents of runs and experiments, rendered from the store's rows:
// the one place they are built. The REST routes answer with them (GET
// /api/runs/{id}, /api/experiments/{id}, list entries, an experiment's runs)
// and the live hub's look-ups and a run's final state on /ws are the same
// documents, read from the store directly.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "service/worker_pool.hpp"
#include "store/store.hpp"

namespace endoswarm::service {

/// A run as GET /api/experiments/{id}/runs lists it (GET /api/runs/{id} starts
/// with it): a running run's progress is its worker's, any other's the stored one.
nlohmann::json run_summary_view(const store::RunRow& run, const WorkerPool& workers);

/// The body of GET /api/runs/{id}: the summary with its checkpoints, metrics and
/// gland names; nullopt when there is no such run.
std::optional<nlohmann::json> run_view(store::Store& store, const WorkerPool& workers,
                                       std::int64_t run_id);

/// An experiment as JSON text, its stored "config" first (as stored, without
/// parsing it on the common path), with "statistics" (boxplots per robot count
/// and checkpoint over its succeeded runs) when asked: GET
/// /api/experiments/{id} has them, list entries and the answers to POST and
/// cancel do not.
std::string experiment_view_text(store::Store& store, const WorkerPool& workers,
                                 const store::ExperimentRow& row, bool with_statistics);

/// The body of GET /api/experiments/{id} (with statistics) as JSON; nullopt
/// when there is no such experiment.
std::optional<nlohmann::json> experiment_view(store::Store& store, const WorkerPool& workers,
                                              std::int64_t experiment_id);

}  // namespace endoswarm::service
