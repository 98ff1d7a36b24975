// Imports: runs done elsewhere (a plan's jobs), sent whole or batch by batch.
#include <spdlog/spdlog.h>

#include <map>

#include "service/csv.hpp"
#include "service/imports.hpp"
#include "service/routes.hpp"

namespace endoswarm::service {
namespace {

using nlohmann::json;

json import_json(const store::ImportSession& session) {
  return {{"import",
           {{"id", session.id},
            {"plan_id", session.plan_id},
            {"runs_total", session.runs_total},
            {"runs_received", session.runs_received},
            {"link", "/api/imports/" + std::to_string(session.id)}}}};
}

HttpError invalid_import(std::vector<Problem> problems) {
  return invalid_fields("import", std::move(problems));
}

}  // namespace

std::int64_t Routes::commit_import(std::int64_t import_id,
                                   const std::vector<store::NewRun>& expected,
                                   const std::string& scenario, const std::string& plan_id) {
  std::int64_t experiment = 0;
  try {
    experiment =
        api_.store_.commit_import(import_id, expected, decode_staged_run, store::unix_now());
  } catch (const store::StoreError&) {
    // A concurrent commit of the same import won: answer with its experiment.
    const auto existing = api_.store_.experiment_of_plan(plan_id);
    if (!existing) throw;
    experiment = *existing;
  }
  spdlog::info("event=experiment_imported experiment={} runs={} scenario={} plan={}", experiment,
               expected.size(), scenario, plan_id);
  return experiment;
}

// Opens an import (or answers with the experiment that already holds the plan);
// with "runs", the whole import in one request.
Reply Routes::import_experiment() {
  const json body = request_json();
  const auto header = parse_import_header(body, {"runs"});
  const auto expected = new_runs(header.config);
  const auto opening = api_.store_.open_import(
      header.plan_id, header.config.name, header.stored_config.dump(), int(expected.size()),
      store::unix_now(), import_limits.max_sessions, import_limits.idle_s);
  if (opening.experiment_id) return experiment_reply(*opening.experiment_id, http::status::ok);
  if (!opening.session)
    throw HttpError(http::status::too_many_requests,
                    std::to_string(opening.open_sessions) + " imports are open, the most there " +
                        "may be; finish one, or wait until one has been idle for " +
                        std::to_string(int(import_limits.idle_s)) + " s and is dropped");
  const auto& session = *opening.session;
  if (const auto runs = body.find("runs"); runs != body.end()) {
    if (!runs->is_array() || runs->size() != expected.size())
      throw invalid_import(
          {{"/runs", "must hold the experiment's " + std::to_string(expected.size()) +
                         " runs, every robot count x repetition once"}});
    std::vector<Problem> problems;
    std::vector<std::pair<int, std::string>> staged;
    for (std::size_t i = 0; i < expected.size() && problems.size() < import_limits.max_problems;
         ++i)
      if (auto output = imported_output((*runs)[i], expected[i], header.config,
                                        "/runs/" + std::to_string(i), problems))
        staged.emplace_back(int(i), encode_staged_run(*output));
    if (!problems.empty()) throw invalid_import(std::move(problems));
    api_.store_.stage_import_runs(session.id, staged, store::unix_now());
    const auto id = commit_import(session.id, expected, header.config.scenario, header.plan_id);
    return experiment_reply(id, http::status::created);
  }
  spdlog::info("event=import_opened import={} runs={} plan={} resumed={}", session.id,
               session.runs_total, header.plan_id, opening.resumed);
  auto response = json_response(request_, import_json(session),
                                opening.resumed ? http::status::ok : http::status::created);
  response.set(http::field::location, "/api/imports/" + std::to_string(session.id));
  return response;
}

// A batch of an open import: {"runs": [...], "traces": [...], "commit": bool}.
Reply Routes::import_batch() {
  const auto id = id_at(2, "import");
  const json body = request_json();
  auto session = api_.store_.import_session(id);
  if (!session)
    not_found("import " + std::to_string(id) +
              " (it was committed, dropped after being idle, or the server restarted: open it "
              "again with POST /api/imports)");
  if (!body.is_object())
    throw invalid_import({{"", "must be an object with runs, traces and commit"}});
  for (const auto& [key, value] : body.items())
    if (key != "runs" && key != "traces" && key != "commit")
      throw invalid_import({{"/" + key, "is not a field of an import batch"}});
  const auto config = import_config(session->config_json);
  const auto expected = new_runs(config);
  std::vector<Problem> problems;
  const auto index_of = [&](const json& item, const std::string& path) -> std::optional<int> {
    const auto& index = item.is_object() ? item.value("index", json()) : json();
    if (!index.is_number_unsigned() || index.get<std::uint64_t>() >= expected.size()) {
      problems.push_back({path + "/index", "must be a run index of the plan, from 0 to " +
                                               std::to_string(expected.size() - 1)});
      return std::nullopt;
    }
    return index.get<int>();
  };
  std::vector<std::pair<int, std::string>> staged;
  std::map<int, std::vector<std::string>> glands;  // of the runs in this batch
  const auto& runs = body.value("runs", json::array());
  if (!runs.is_array()) problems.push_back({"/runs", "must be an array of runs"});
  for (std::size_t i = 0; runs.is_array() && i < runs.size(); ++i) {
    if (problems.size() >= import_limits.max_problems) break;
    const std::string path = "/runs/" + std::to_string(i);
    const auto index = index_of(runs[i], path);
    if (!index) continue;
    if (auto output = imported_output(runs[i], expected[*index], config, path, problems)) {
      glands[*index] = json::parse(output->gland_names_json).get<std::vector<std::string>>();
      staged.emplace_back(*index, encode_staged_run(*output));
    }
  }
  std::vector<std::pair<int, std::vector<store::TraceRowData>>> traces;
  const auto& trace_items = body.value("traces", json::array());
  if (!trace_items.is_array()) problems.push_back({"/traces", "must be an array of traces"});
  for (std::size_t i = 0; trace_items.is_array() && i < trace_items.size(); ++i) {
    if (problems.size() >= import_limits.max_problems) break;
    const std::string path = "/traces/" + std::to_string(i);
    const auto index = index_of(trace_items[i], path);
    if (!index) continue;
    const auto& csv = trace_items[i].value("csv", json());
    if (!csv.is_string()) {
      problems.push_back({path + "/csv", "must be the text of run-I.trace.csv (or a part)"});
      continue;
    }
    if (max_trace_samples(config) == 0) {
      problems.push_back({path, "the experiment has no traces (its trace_interval_s is 0)"});
      continue;
    }
    if (!glands.count(*index)) {
      const auto payload = api_.store_.staged_import_run(id, *index);
      if (!payload) {
        problems.push_back({path, "send run " + std::to_string(*index) +
                                      " (in \"runs\") before or with its trace"});
        continue;
      }
      glands[*index] =
          json::parse(decode_staged_run(*payload).gland_names_json).get<std::vector<std::string>>();
    }
    if (auto rows =
            parse_trace_csv(csv.get_ref<const std::string&>(), glands[*index],
                            expected[*index].robots, config.duration_s, path + "/csv", problems))
      traces.emplace_back(*index, std::move(*rows));
  }
  const auto& commit = body.value("commit", json(false));
  if (!commit.is_boolean()) problems.push_back({"/commit", "must be true or false"});
  if (!problems.empty()) throw invalid_import(std::move(problems));
  if (!staged.empty()) api_.store_.stage_import_runs(id, staged, store::unix_now());
  for (const auto& [index, rows] : traces)
    if (!api_.store_.stage_import_trace(id, index, rows, max_trace_samples(config),
                                        store::unix_now()))
      throw invalid_import({{"/traces", "run " + std::to_string(index) + " would hold more than " +
                                            std::to_string(max_trace_samples(config)) +
                                            " trace samples (duration / trace_interval_s + 2)"}});
  if (commit.get<bool>()) {
    if (const auto missing = api_.store_.missing_import_runs(id, 100); !missing.empty()) {
      HttpError error(
          http::status::conflict,
          "the import cannot be committed: " +
              std::to_string(expected.size() - api_.store_.import_session(id)->runs_received) +
              " of its " + std::to_string(expected.size()) + " runs are missing");
      error.extra["missing"] = missing;
      throw error;
    }
    const auto experiment = commit_import(id, expected, config.scenario, session->plan_id);
    return experiment_reply(experiment, http::status::created);
  }
  session = api_.store_.import_session(id);
  return json_response(request_, import_json(*session));
}

}  // namespace endoswarm::service
