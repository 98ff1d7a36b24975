// Runs: one run, its events, its trace (JSON or CSV, streamed) and its world.
#include <algorithm>
#include <cmath>

#include "service/csv.hpp"
#include "service/routes.hpp"
#include "service/views.hpp"

namespace endoswarm::service {
namespace {

using nlohmann::json;

// A trace row as a JSON array aligned with `chosen`: the CSV row is valid JSON
// except the behaviour, which needs quotes, and the flags, which are booleans.
void append_trace_json_row(std::string& out, std::string& line, const store::TraceRowData& row,
                           const std::vector<std::size_t>& chosen, std::size_t glands) {
  line.clear();
  append_trace_csv_row(line, row, chosen, glands);
  line.pop_back();
  out.push_back('[');
  std::size_t start = 0;
  for (std::size_t i = 0; i < chosen.size(); ++i) {
    const auto end = std::min(line.find(',', start), line.size());
    if (i) out.push_back(',');
    const auto value = std::string_view(line).substr(start, end - start);
    if (chosen[i] == trace_column_behaviour)
      out += json(value).dump();
    else if (is_trace_flag_column(chosen[i]))
      out += value == "1" ? "true" : "false";
    else
      out += value.empty() ? "null" : value;
    start = end + 1;
  }
  out.push_back(']');
}

}  // namespace

Reply Routes::get_run() {
  const auto id = id_at(2, "run");
  const auto body = run_view(api_.store_, api_.workers_, id);
  if (!body) not_found("run " + std::to_string(id));
  return json_response(request_, *body);
}

Reply Routes::run_events() {
  const auto id = id_at(2, "run");
  if (!api_.store_.run(id)) not_found("run " + std::to_string(id));
  json events = json::array();
  for (const auto& e : api_.store_.events(id))
    events.push_back(
        {{"t_s", e.t_s}, {"robot", e.robot}, {"kind", e.kind}, {"success", e.success}});
  return json_response(request_, json{{"run_id", id}, {"events", events}});
}

Reply Routes::run_trace() {
  const auto id = id_at(2, "run");
  const auto run = api_.store_.run(id);
  if (!run) not_found("run " + std::to_string(id));
  const auto gland_names = run->gland_names_json
                               ? json::parse(*run->gland_names_json).get<std::vector<std::string>>()
                               : std::vector<std::string>{};
  const auto columns = trace_columns(gland_names);

  store::TraceQuery query;
  std::vector<Problem> problems;
  std::vector<std::size_t> chosen;
  bool csv = false;
  const auto& q = target_.query;
  if (const auto it = q.find("robot"); it != q.end()) {
    const auto v = parse_number(it->second);
    if (!v || *v < 0 || std::floor(*v) != *v || *v >= run->robots)
      problems.push_back(
          {"robot", "must be a robot index from 0 to " + std::to_string(run->robots - 1)});
    else
      query.robot = int(*v);
  }
  for (const char* bound : {"from_s", "to_s"})
    if (const auto it = q.find(bound); it != q.end()) {
      const auto v = parse_number(it->second);
      if (!v)
        problems.push_back({bound, "must be a number of seconds"});
      else
        (std::string_view(bound) == "from_s" ? query.from_s : query.to_s) = *v;
    }
  if (const auto it = q.find("format"); it != q.end()) {
    if (it->second == "csv")
      csv = true;
    else if (it->second != "json")
      problems.push_back({"format", "must be json or csv"});
  }
  if (const auto it = q.find("fields"); it != q.end() && !it->second.empty()) {
    chosen = {0, 1};  // t_s and robot always lead
    std::string_view rest = it->second;
    while (!rest.empty()) {
      const auto comma = rest.find(',');
      const std::string field(rest.substr(0, comma));
      rest = comma == std::string_view::npos ? std::string_view() : rest.substr(comma + 1);
      const auto found = std::find(columns.begin(), columns.end(), field);
      if (found == columns.end())
        problems.push_back({"fields", "unknown trace field '" + field + "'"});
      else if (const auto index = std::size_t(found - columns.begin());
               std::find(chosen.begin(), chosen.end(), index) == chosen.end())
        chosen.push_back(index);
    }
  } else {
    for (std::size_t i = 0; i < columns.size(); ++i) chosen.push_back(i);
  }
  if (!problems.empty())
    throw HttpError(http::status::bad_request, "invalid trace query parameters", problems);

  // The end is fixed now: a trace still being written (a running run) is sent
  // up to its last sample at this moment.
  const auto last = api_.store_.last_trace_time(id, query);
  std::string prefix;
  if (csv) {
    for (std::size_t i = 0; i < chosen.size(); ++i) {
      if (i) prefix.push_back(',');
      prefix += columns[chosen[i]];
    }
    prefix.push_back('\n');
  } else {
    json header = {{"run_id", id}, {"gland_names", gland_names}, {"columns", json::array()}};
    for (const auto index : chosen) header["columns"].push_back(columns[index]);
    // Rows are arrays aligned with "columns", written directly for speed.
    prefix = header.dump();
    prefix.pop_back();
    prefix += ",\"rows\":[";
  }
  auto head = streamed_head(request_, csv ? "text/csv; charset=utf-8" : "application/json");
  struct Download {
    std::string prefix;
    std::optional<double> after;
    bool first_row = true;
    std::string line;
  };
  auto state = std::make_shared<Download>();
  state->prefix = std::move(prefix);
  if (last) query.to_s = *last;
  // Samples per piece: about download_page_rows rows.
  const std::size_t rows_per_sample = query.robot ? 1 : std::size_t(std::max(1, run->robots));
  const std::size_t samples = std::max<std::size_t>(1, download_page_rows / rows_per_sample);
  auto& store = api_.store_;
  return Reply(std::move(head), [&store, id, query, last, csv, chosen, samples, state,
                                 glands = gland_names.size()](std::string& out) {
    if (!state->prefix.empty()) out = std::exchange(state->prefix, {});
    if (last && (!state->after || *state->after < *last)) {
      const auto read = store.for_each_trace_page(
          id, query, state->after, samples, [&](const store::TraceRowData& row) {
            if (csv) return append_trace_csv_row(out, row, chosen, glands);
            if (!state->first_row) out.push_back(',');
            state->first_row = false;
            append_trace_json_row(out, state->line, row, chosen, glands);
          });
      // No sample before the end fixed at the start: the trace went away (its
      // run deleted, or put back in the queue and started again).
      if (!read)
        throw std::runtime_error("the trace of run " + std::to_string(id) +
                                 " was removed during the download (run deleted or requeued)");
      state->after = read;
      if (*read < *last) return true;
    }
    if (!csv) out += "]}";
    return false;
  });
}

Reply Routes::run_world() {
  const auto id = id_at(2, "run");
  if (!api_.store_.run(id)) not_found("run " + std::to_string(id));
  const auto world = api_.store_.run_world(id);
  if (!world) not_found("the world of run " + std::to_string(id) + " (it has not run yet)");
  return json_response(request_, http::status::ok, *world);
}

}  // namespace endoswarm::service
