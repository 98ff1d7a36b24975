#include "service/metrics.hpp"

#include <prometheus/counter.h>
#include <prometheus/gauge.h>
#include <prometheus/histogram.h>
#include <prometheus/registry.h>
#include <prometheus/text_serializer.h>
#include <sys/resource.h>
#include <unistd.h>

#include <array>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <mutex>
#include <shared_mutex>
#include <sstream>
#include <tuple>

#include "endoswarm/version.hpp"
#include "store/store.hpp"

namespace endoswarm::service {
namespace {

namespace pm = prometheus;

// Methods are counted by name only when they are ones HTTP defines (a label
// value a client cannot invent); any other is "other".
std::string_view method_label(std::string_view method) {
  static constexpr std::array<std::string_view, 9> known = {
      "GET", "HEAD", "POST", "PUT", "DELETE", "PATCH", "OPTIONS", "CONNECT", "TRACE"};
  for (const auto name : known)
    if (name == method) return name;
  return "other";
}

// Seconds of HTTP handling: 50 µs to 2.5 s.
const pm::Histogram::BucketBoundaries request_buckets = {
    0.00005, 0.0001, 0.00025, 0.0005, 0.001, 0.0025, 0.005, 0.01, 0.025, 0.05, 0.1, 0.25, 1, 2.5};
// Wall seconds of a run: 50 ms to 1 h.
const pm::Histogram::BucketBoundaries run_wall_buckets = {0.05, 0.1, 0.25, 0.5, 1,   2.5,  5,   10,
                                                          25,   60,  120,  300, 600, 1800, 3600};
// Simulated seconds per wall second: real time (1) to 20,000 times faster.
const pm::Histogram::BucketBoundaries realtime_factor_buckets = {
    1, 2, 5, 10, 25, 50, 100, 250, 500, 1000, 2500, 5000, 10000, 20000};
// Seconds holding the writer for one write transaction: 10 µs to 5 s.
const pm::Histogram::BucketBoundaries write_buckets = {
    0.00001, 0.000025, 0.00005, 0.0001, 0.00025, 0.0005, 0.001, 0.0025,
    0.005,   0.01,     0.025,   0.05,   0.1,     0.5,    1,     5};

pm::MetricFamily gauge_family(std::string name, std::string help) {
  pm::MetricFamily family;
  family.name = std::move(name);
  family.help = std::move(help);
  family.type = pm::MetricType::Gauge;
  return family;
}

void add_gauge(pm::MetricFamily& family, double value,
               std::vector<pm::ClientMetric::Label> labels = {}) {
  pm::ClientMetric metric;
  metric.label = std::move(labels);
  metric.gauge.value = value;
  family.metric.push_back(std::move(metric));
}

// The series of endoswarm_runs_finished_total for runs that ended with `status`.
pm::Counter& finished_counter(pm::Family<pm::Counter>& family, store::RunStatus status) {
  return family.Add({{"status", to_string(status)}});
}

std::uintmax_t file_bytes(const std::filesystem::path& path) {
  std::error_code error;
  const auto size = std::filesystem::file_size(path, error);
  return error ? 0 : size;
}

// The standard process_* metrics (as Prometheus's own client libraries name
// them), from /proc/self/stat, /proc/stat and /proc/self/fd.
void append_process_metrics(std::vector<pm::MetricFamily>& families) {
  std::ifstream stat_file("/proc/self/stat");
  std::string stat((std::istreambuf_iterator<char>(stat_file)), std::istreambuf_iterator<char>());
  // Fields after the command name (which is in parentheses and may hold spaces).
  const auto close = stat.rfind(')');
  if (close == std::string::npos) return;
  std::istringstream fields(stat.substr(close + 2));
  std::vector<std::string> field;
  for (std::string word; fields >> word;) field.push_back(word);
  // field[0] is stat's field 3 (state); utime is field 14, stime 15, starttime 22,
  // vsize 23, rss 24.
  const auto at = [&](std::size_t stat_field) -> double {
    const std::size_t index = stat_field - 3;
    return index < field.size() ? std::strtod(field[index].c_str(), nullptr) : 0.0;
  };
  const double ticks = static_cast<double>(sysconf(_SC_CLK_TCK));
  const double page_bytes = static_cast<double>(sysconf(_SC_PAGESIZE));

  pm::MetricFamily cpu;
  cpu.name = "process_cpu_seconds_total";
  cpu.help = "Total user and system CPU time spent in seconds.";
  cpu.type = pm::MetricType::Counter;
  pm::ClientMetric cpu_value;
  cpu_value.counter.value = (at(14) + at(15)) / ticks;
  cpu.metric.push_back(cpu_value);
  families.push_back(std::move(cpu));

  auto rss = gauge_family("process_resident_memory_bytes", "Resident memory size in bytes.");
  add_gauge(rss, at(24) * page_bytes);
  families.push_back(std::move(rss));
  auto vsize = gauge_family("process_virtual_memory_bytes", "Virtual memory size in bytes.");
  add_gauge(vsize, at(23));
  families.push_back(std::move(vsize));

  double boot_time = 0;
  std::ifstream system_stat("/proc/stat");
  for (std::string line; std::getline(system_stat, line);)
    if (line.rfind("btime ", 0) == 0) boot_time = std::strtod(line.c_str() + 6, nullptr);
  auto start = gauge_family("process_start_time_seconds",
                            "Start time of the process since unix epoch in seconds.");
  add_gauge(start, boot_time + at(22) / ticks);
  families.push_back(std::move(start));

  std::error_code error;
  double open_fds = 0;
  for (auto it = std::filesystem::directory_iterator("/proc/self/fd", error);
       !error && it != std::filesystem::directory_iterator(); it.increment(error))
    ++open_fds;
  auto fds = gauge_family("process_open_fds", "Number of open file descriptors.");
  add_gauge(fds, open_fds);
  families.push_back(std::move(fds));
  rlimit limit{};
  if (getrlimit(RLIMIT_NOFILE, &limit) == 0) {
    auto max_fds = gauge_family("process_max_fds", "Maximum number of open file descriptors.");
    add_gauge(max_fds, limit.rlim_cur == RLIM_INFINITY ? -1.0 : double(limit.rlim_cur));
    families.push_back(std::move(max_fds));
  }
}

}  // namespace

// Orders (method, route[, status]) keys held as strings and looked up as
// string_views, element by element as views (libstdc++'s tuple cannot compare
// a string with a string_view under clang 14, so std::less<> does not do).
struct ViewLess {
  using is_transparent = void;
  template <class A, class B>
  bool operator()(const A& a, const B& b) const {
    return views(a) < views(b);
  }
  template <class... T>
  static auto views(const std::tuple<T...>& key) {
    return std::apply([](const auto&... e) { return std::make_tuple(view(e)...); }, key);
  }
  static std::string_view view(const std::string& text) { return text; }
  static std::string_view view(std::string_view text) { return text; }
  static int view(int number) { return number; }
};

struct Metrics::Impl {
  pm::Registry registry;

  pm::Family<pm::Counter>& requests = pm::BuildCounter()
                                          .Name("endoswarm_http_requests_total")
                                          .Help(
                                              "HTTP requests answered, by method, route "
                                              "template and status code.")
                                          .Register(registry);
  pm::Family<pm::Histogram>& request_seconds =
      pm::BuildHistogram()
          .Name("endoswarm_http_request_duration_seconds")
          .Help("Time to answer an HTTP request (routing, store, rendering), by method and route.")
          .Register(registry);

  pm::Family<pm::Counter>& runs_finished =
      pm::BuildCounter()
          .Name("endoswarm_runs_finished_total")
          .Help("Runs this process finished and recorded, by outcome.")
          .Register(registry);
  pm::Counter& succeeded = finished_counter(runs_finished, store::RunStatus::succeeded);
  pm::Counter& failed = finished_counter(runs_finished, store::RunStatus::failed);
  pm::Counter& cancelled = finished_counter(runs_finished, store::RunStatus::cancelled);
  pm::Histogram& run_wall = pm::BuildHistogram()
                                .Name("endoswarm_run_wall_seconds")
                                .Help("Wall time of a succeeded run, seconds.")
                                .Register(registry)
                                .Add({}, run_wall_buckets);
  pm::Histogram& realtime_factor =
      pm::BuildHistogram()
          .Name("endoswarm_run_realtime_factor")
          .Help("Simulated seconds per wall second of a succeeded run.")
          .Register(registry)
          .Add({}, realtime_factor_buckets);
  pm::Counter& robot_seconds =
      pm::BuildCounter()
          .Name("endoswarm_simulated_robot_seconds_total")
          .Help(
              "Simulated seconds times robots of the succeeded runs (rate(): robot-seconds "
              "simulated per second).")
          .Register(registry)
          .Add({});
  pm::Counter& store_failures =
      pm::BuildCounter()
          .Name("endoswarm_store_write_failures_total")
          .Help(
              "Store writes of the workers that failed (claims, outcomes, retries of an "
              "outcome), each also logged; see /api/health for runs left unrecorded.")
          .Register(registry)
          .Add({});

  pm::Gauge& connections = pm::BuildGauge()
                               .Name("endoswarm_http_connections")
                               .Help(
                                   "Open connections, HTTP and WebSocket (at most serve "
                                   "--max-connections).")
                               .Register(registry)
                               .Add({});
  pm::Counter& connections_refused =
      pm::BuildCounter()
          .Name("endoswarm_http_connections_refused_total")
          .Help("Connections answered 503 and closed because --max-connections were open.")
          .Register(registry)
          .Add({});

  pm::Gauge& viewers = pm::BuildGauge()
                           .Name("endoswarm_ws_viewers")
                           .Help("Open live WebSocket connections (/ws).")
                           .Register(registry)
                           .Add({});
  pm::Counter& frames_sent = pm::BuildCounter()
                                 .Name("endoswarm_ws_frames_sent_total")
                                 .Help("Live frames written to WebSocket clients.")
                                 .Register(registry)
                                 .Add({});
  pm::Counter& frames_dropped =
      pm::BuildCounter()
          .Name("endoswarm_ws_frames_dropped_total")
          .Help(
              "Live frames replaced by a newer frame of the same run before a slow client "
              "was sent them.")
          .Register(registry)
          .Add({});
  pm::Counter& messages_dropped =
      pm::BuildCounter()
          .Name("endoswarm_ws_messages_dropped_total")
          .Help(
              "World, event and status messages dropped because a slow client's queue was "
              "full.")
          .Register(registry)
          .Add({});

  pm::Histogram& write_seconds =
      pm::BuildHistogram()
          .Name("endoswarm_sqlite_write_duration_seconds")
          .Help("Time one write transaction holds SQLite's writer connection, seconds.")
          .Register(registry)
          .Add({}, write_buckets);

  pm::Gauge& build_info = pm::BuildGauge()
                              .Name("endoswarm_build_info")
                              .Help("Always 1; the label names the endoswarm version.")
                              .Register(registry)
                              .Add({{"version", endoswarm::version}}, 1.0);

  // Looked up per request without building a label map (a std::map of three
  // strings) each time: (method, route, status) -> its counter.
  std::shared_mutex lookup_mutex;
  std::map<std::tuple<std::string, std::string, int>, pm::Counter*, ViewLess> request_counters;
  std::map<std::tuple<std::string, std::string>, pm::Histogram*, ViewLess> request_histograms;
  // One scrape at a time reads the store and renders.
  std::mutex scrape_mutex;
};

Metrics::Metrics() : impl_(std::make_unique<Impl>()) {}
Metrics::~Metrics() = default;

void Metrics::observe_request(std::string_view method, std::string_view route, int status,
                              double seconds) {
  method = method_label(method);
  const auto counter_key = std::make_tuple(method, route, status);
  const auto histogram_key = std::make_tuple(method, route);
  pm::Counter* counter = nullptr;
  pm::Histogram* histogram = nullptr;
  {
    std::shared_lock lock(impl_->lookup_mutex);
    if (auto it = impl_->request_counters.find(counter_key); it != impl_->request_counters.end())
      counter = it->second;
    if (auto it = impl_->request_histograms.find(histogram_key);
        it != impl_->request_histograms.end())
      histogram = it->second;
  }
  if (!counter || !histogram) {
    std::unique_lock lock(impl_->lookup_mutex);
    const std::string method_text(method), route_text(route);
    if (!counter) {
      counter = &impl_->requests.Add(
          {{"method", method_text}, {"route", route_text}, {"status", std::to_string(status)}});
      impl_->request_counters.emplace(std::make_tuple(method_text, route_text, status), counter);
    }
    if (!histogram) {
      histogram = &impl_->request_seconds.Add({{"method", method_text}, {"route", route_text}},
                                              request_buckets);
      impl_->request_histograms.emplace(std::make_tuple(method_text, route_text), histogram);
    }
  }
  counter->Increment();
  histogram->Observe(seconds);
}

void Metrics::run_finished(RunOutcome outcome, int robots, double wall_s, double simulated_s) {
  switch (outcome) {
    case RunOutcome::succeeded:
      impl_->succeeded.Increment();
      impl_->run_wall.Observe(wall_s);
      if (wall_s > 0) impl_->realtime_factor.Observe(simulated_s / wall_s);
      if (simulated_s > 0 && robots > 0) impl_->robot_seconds.Increment(simulated_s * robots);
      break;
    case RunOutcome::failed:
      impl_->failed.Increment();
      break;
    case RunOutcome::cancelled:
      impl_->cancelled.Increment();
      break;
  }
}

void Metrics::connection_opened() {
  impl_->connections.Increment();
}
void Metrics::connection_closed() {
  impl_->connections.Decrement();
}
void Metrics::connection_refused() {
  impl_->connections_refused.Increment();
}
void Metrics::viewer_connected() {
  impl_->viewers.Increment();
}
void Metrics::viewer_disconnected() {
  impl_->viewers.Decrement();
}
void Metrics::frame_sent() {
  impl_->frames_sent.Increment();
}
void Metrics::frame_dropped() {
  impl_->frames_dropped.Increment();
}
void Metrics::message_dropped() {
  impl_->messages_dropped.Increment();
}
void Metrics::store_write_failed() {
  impl_->store_failures.Increment();
}
void Metrics::observe_write(double seconds) {
  impl_->write_seconds.Observe(seconds);
}

std::string Metrics::scrape(store::Store& store) {
  std::lock_guard lock(impl_->scrape_mutex);
  auto families = impl_->registry.Collect();

  // Runs per status, as the store holds them (every process's runs, since the
  // database was created): a gauge, read now.
  auto runs = gauge_family("endoswarm_runs", "Runs in the database, by status.");
  // Keyed by the text, so that the series come in its alphabetical order.
  std::map<std::string, std::int64_t> counts;
  for (const auto status : store::all_run_statuses) counts[to_string(status)] = 0;
  bool readable = true;
  try {
    for (const auto& [status, count] : store.run_counts()) counts[to_string(status)] = count;
  } catch (const std::exception&) {
    readable = false;  // the gauge is left out, and endoswarm_sqlite_up says why
  }
  if (readable) {
    for (const auto& [status, count] : counts) add_gauge(runs, double(count), {{"status", status}});
    families.push_back(std::move(runs));
  }
  auto up =
      gauge_family("endoswarm_sqlite_up", "1 when the database answered this scrape's query.");
  add_gauge(up, readable ? 1.0 : 0.0);
  families.push_back(std::move(up));

  const std::filesystem::path path = store.path();
  auto size = gauge_family("endoswarm_sqlite_database_bytes", "Size of the SQLite database file.");
  add_gauge(size, double(file_bytes(path)));
  families.push_back(std::move(size));
  auto wal = gauge_family("endoswarm_sqlite_wal_bytes",
                          "Size of the SQLite write-ahead log (the -wal file).");
  add_gauge(wal, double(file_bytes(path.string() + "-wal")));
  families.push_back(std::move(wal));

  append_process_metrics(families);

  std::ostringstream out;
  pm::TextSerializer().Serialize(out, families);
  return std::move(out).str();
}

}  // namespace endoswarm::service
