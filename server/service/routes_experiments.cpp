// Experiments: list, create, read, cancel and delete; their runs and results.csv.
#include <spdlog/spdlog.h>

#include <algorithm>
#include <mutex>
#include <shared_mutex>

#include "service/csv.hpp"
#include "service/routes.hpp"
#include "service/views.hpp"

namespace endoswarm::service {
namespace {

using nlohmann::json;

void append_results_csv_row(std::string& csv, std::int64_t experiment_id,
                            const store::ExperimentCheckpointRow& row) {
  append_number(csv, static_cast<long long>(experiment_id));
  csv.push_back(',');
  append_number(csv, static_cast<long long>(row.run_id));
  csv.push_back(',');
  append_number(csv, static_cast<long long>(row.robots));
  csv.push_back(',');
  append_number(csv, static_cast<long long>(row.repetition));
  csv.push_back(',');
  csv += std::to_string(row.seed);
  csv.push_back(',');
  append_number(csv, row.checkpoint.t_s);
  csv.push_back(',');
  append_number(csv, static_cast<long long>(row.checkpoint.collected));
  csv.push_back(',');
  append_number(csv, double(row.checkpoint.collected) / row.robots);
  csv.push_back(',');
  bool first = true;
  for (const auto& v : json::parse(row.checkpoint.per_robot_json)) {
    if (!first) csv.push_back(';');
    first = false;
    append_number(csv, v.get<long long>());
  }
  csv.push_back('\n');
}

}  // namespace

std::string Routes::experiment_text(const store::ExperimentRow& row, bool with_statistics) {
  return experiment_view_text(api_.store_, api_.workers_, row, with_statistics);
}

bool Routes::append_list_entry(std::string& out, const store::ExperimentHead& head) {
  if (is_terminal(head.status) && api_.use_kept(api_.finished_summary_cache_, head.id,
                                                [&](const std::string& text) { out += text; }))
    return true;
  const auto deletions = api_.cache_deletions();
  const auto row = api_.store_.experiment(head.id);
  if (!row) return false;  // deleted since the page was read
  std::string text = experiment_text(*row, false);
  out += text;
  if (is_terminal(row->status))
    api_.keep_rendered(api_.finished_summary_cache_, Api::max_cached_list_entries, row->id,
                       std::move(text), deletions);
  return true;
}

Reply Routes::list_experiments() {
  int limit = 50;
  std::optional<std::int64_t> cursor;
  std::optional<store::ExperimentStatus> status;
  std::vector<Problem> problems;
  if (const auto it = target_.query.find("limit"); it != target_.query.end()) {
    const auto v = parse_id(it->second);
    if (!v || *v > 500)
      problems.push_back({"limit", "must be a whole number from 1 to 500"});
    else
      limit = int(*v);
  }
  if (const auto it = target_.query.find("cursor"); it != target_.query.end()) {
    cursor = parse_id(it->second);
    if (!cursor) problems.push_back({"cursor", "must be a cursor from a previous next_cursor"});
  }
  if (const auto it = target_.query.find("status"); it != target_.query.end()) {
    status = store::parse_run_status(it->second);
    if (!status) {
      std::string names;
      for (const auto known : store::all_run_statuses)
        names += (names.empty() ? "" : ", ") + std::string(to_string(known));
      problems.push_back({"status", "must be one of " + names});
    }
  }
  if (!problems.empty())
    throw HttpError(http::status::bad_request, "invalid query parameters", problems);
  // One extra row tells whether there is a next page.
  auto heads = api_.store_.list_experiment_heads(limit + 1, cursor, status);
  std::string next = "null";
  if (heads.size() > std::size_t(limit)) {
    heads.pop_back();
    next = '"' + std::to_string(heads.back().id) + '"';
  }
  std::string out = "{\"experiments\":[";
  out.reserve(heads.size() * 800);
  const auto first = out.size();
  for (const auto& head : heads) {
    const auto before = out.size();
    if (before > first) out.push_back(',');
    if (!append_list_entry(out, head)) out.resize(before);
  }
  out += "],\"next_cursor\":" + next + "}";
  return json_response(request_, http::status::ok, std::move(out));
}

Reply Routes::create_experiment() {
  const json body = request_json();
  sim::ExperimentSpec config;
  try {
    config = sim::from_json(body, api_.options_.limits);
  } catch (const ValidationError& e) {
    throw invalid_fields("experiment", e.problems());
  }
  const auto runs = new_runs(config);
  std::int64_t id = 0;
  try {
    id = api_.store_.create_experiment(
        config.name, sim::to_json(config).dump(), runs, store::unix_now(), config.priority,
        store::WorkBudget{api_.options_.max_server_robot_seconds, config.robot_seconds()});
  } catch (const store::WorkBudgetExceeded& e) {
    const auto number = [](double v) { return json(v).dump(); };
    HttpError error(http::status::unprocessable_entity,
                    "the server's budget of " + number(e.budget.max_robot_seconds) +
                        " robot-seconds of queued and running work (serve "
                        "--server-budget-robot-s) holds " +
                        number(e.held_robot_seconds) + "; this experiment's " +
                        number(e.budget.new_robot_seconds) +
                        " would exceed it: submit it later, or a smaller one",
                    {{"", "the server's work budget would be exceeded"}});
    error.extra["budget"] = "server";
    error.extra["budget_robot_seconds"] = e.budget.max_robot_seconds;
    error.extra["held_robot_seconds"] = e.held_robot_seconds;
    error.extra["experiment_robot_seconds"] = e.budget.new_robot_seconds;
    throw error;
  }
  api_.workers_.notify();
  spdlog::info("event=experiment_created experiment={} runs={} scenario={}", id, runs.size(),
               config.scenario);
  return experiment_reply(id, http::status::created);
}

Reply Routes::experiment_reply(std::int64_t id, http::status status) {
  const auto row = api_.store_.experiment(id);
  if (!row) not_found("experiment " + std::to_string(id));
  auto response = json_response(request_, status, experiment_text(*row, false));
  response.set(http::field::location, "/api/experiments/" + std::to_string(id));
  return response;
}

Reply Routes::get_experiment() {
  const auto id = id_at(2, "experiment");
  std::optional<Response> kept;
  if (api_.use_kept(api_.finished_experiment_cache_, id, [&](const std::string& text) {
        kept = json_response(request_, http::status::ok, text);
      }))
    return std::move(*kept);
  const auto deletions = api_.cache_deletions();
  const auto row = api_.store_.experiment(id);
  if (!row) not_found("experiment " + std::to_string(id));
  std::string body = experiment_text(*row, true);
  if (is_terminal(row->status))
    api_.keep_rendered(api_.finished_experiment_cache_, Api::max_cached_experiments, id, body,
                       deletions);
  return json_response(request_, http::status::ok, std::move(body));
}

Reply Routes::delete_experiment() {
  const auto id = id_at(2, "experiment");
  switch (api_.store_.delete_experiment(id)) {
    case store::DeleteOutcome::not_found:
      not_found("experiment " + std::to_string(id));
    case store::DeleteOutcome::still_running:
      throw HttpError(http::status::conflict,
                      "experiment " + std::to_string(id) +
                          " has running runs; cancel it first and delete it once it stopped");
    case store::DeleteOutcome::deleted:
      break;
  }
  {
    std::unique_lock lock(api_.cache_mutex_);
    ++api_.deletions_;
    api_.finished_experiment_cache_.erase(id);
    api_.finished_summary_cache_.erase(id);
  }
  spdlog::info("event=experiment_deleted experiment={}", id);
  Response response(http::status::no_content, request_.version());
  response.keep_alive(request_.keep_alive());
  response.prepare_payload();
  return response;
}

Reply Routes::cancel_experiment() {
  const auto id = id_at(2, "experiment");
  const auto result = api_.store_.cancel_experiment(id, store::unix_now());
  if (result.outcome == store::CancelOutcome::not_found)
    not_found("experiment " + std::to_string(id));
  if (result.outcome == store::CancelOutcome::already_finished) {
    HttpError error(http::status::conflict, "experiment " + std::to_string(id) +
                                                " already finished (" + to_string(result.status) +
                                                ")");
    error.extra["experiment_status"] = to_string(result.status);
    throw error;
  }
  api_.workers_.cancel_runs(result.running_run_ids);
  spdlog::info("event=experiment_cancelled experiment={} running_runs={}", id,
               result.running_run_ids.size());
  const auto row = api_.store_.experiment(id);
  return json_response(request_, http::status::accepted, experiment_text(*row, false));
}

Reply Routes::experiment_runs() {
  const auto id = id_at(2, "experiment");
  if (!api_.store_.experiment(id)) not_found("experiment " + std::to_string(id));
  json runs = json::array();
  for (const auto& run : api_.store_.runs_of(id))
    runs.push_back(run_summary_view(run, api_.workers_));
  return json_response(request_, json{{"experiment_id", id}, {"runs", runs}});
}

Reply Routes::results_csv() {
  const auto id = id_at(2, "experiment");
  if (!api_.store_.experiment(id)) not_found("experiment " + std::to_string(id));
  auto head = streamed_head(request_, "text/csv; charset=utf-8");
  head.set(http::field::content_disposition,
           "attachment; filename=\"experiment-" + std::to_string(id) + "-results.csv\"");
  // Page by page after the last row sent, so memory stays one page whatever
  // the experiment's size.
  struct Download {
    bool header_sent = false;
    std::optional<store::ExperimentCheckpointCursor> after;
  };
  auto state = std::make_shared<Download>();
  auto& store = api_.store_;
  return Reply(std::move(head), [&store, id, state](std::string& out) {
    if (!state->header_sent) {
      state->header_sent = true;
      out +=
          "experiment_id,run_id,robots,repetition,seed,t_s,collected,collected_per_robot,"
          "per_robot\n";
    }
    const auto rows = store.experiment_checkpoints(id, state->after, download_page_rows);
    for (const auto& row : rows) append_results_csv_row(out, id, row);
    if (!rows.empty())
      state->after = {rows.back().robots, rows.back().repetition, rows.back().checkpoint.t_s};
    if (rows.size() == download_page_rows) return true;
    // A short page is the end, unless the experiment went away meanwhile.
    if (!store.experiment(id))
      throw std::runtime_error("experiment " + std::to_string(id) +
                               " was deleted during the download");
    return false;
  });
}

}  // namespace endoswarm::service
