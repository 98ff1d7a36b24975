// A bounded load test on loopback: 200 WebSocket clients watch one real run, paced
// (as a live run is) and unpaced. Prints the frames per second delivered, the run's
// slowdown against the same run unwatched and the worker's time inside the hub;
// fails only on gross regressions (the machine is shared, so the numbers are
// printed rather than held to the 5% target).
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <memory>
#include <thread>
#include <vector>

#include "endoswarm/sim/run.hpp"
#include "endoswarm/sim/scenario.hpp"
#include "ws_test_support.hpp"

namespace endoswarm::service {
namespace {

using Clock = std::chrono::steady_clock;
namespace beast = boost::beast;
namespace net = boost::asio;
namespace websocket = beast::websocket;
using tcp = net::ip::tcp;
using testing::LiveTestServer;

// A client that counts the frames it reads until its connection closes.
class Viewer : public std::enable_shared_from_this<Viewer> {
 public:
  explicit Viewer(net::io_context& io) : ws_(net::make_strand(io)) {}

  void connect_and_subscribe(unsigned short port, std::int64_t run_id) {
    beast::get_lowest_layer(ws_).connect(tcp::endpoint(net::ip::make_address("127.0.0.1"), port));
    ws_.handshake("127.0.0.1:" + std::to_string(port), "/ws");
    ws_.write(net::buffer(nlohmann::json{{"type", "subscribe"}, {"run", run_id}}.dump()));
  }

  void start_reading() { do_read(); }
  int frames() const { return frames_.load(); }
  bool finished() const { return finished_.load(); }

 private:
  void do_read() {
    ws_.async_read(buffer_, [self = shared_from_this()](beast::error_code error, std::size_t) {
      if (error) return;
      const auto text = beast::buffers_to_string(self->buffer_.data());
      self->buffer_.consume(self->buffer_.size());
      if (text.compare(0, 15, R"({"type":"frame")") == 0) {
        self->frames_.fetch_add(1);
      } else if (text.find(R"("finished":true)") != std::string::npos) {
        self->finished_.store(true);
        return;
      }
      self->do_read();
    });
  }

  websocket::stream<beast::tcp_stream> ws_;
  beast::flat_buffer buffer_;
  std::atomic<int> frames_{0};
  std::atomic<bool> finished_{false};
};

// Forwards to the hub's observer and adds up the time the worker spends in it.
class TimedObserver final : public sim::RunObserver {
 public:
  explicit TimedObserver(std::unique_ptr<sim::RunObserver> inner) : inner_(std::move(inner)) {}
  double frame_interval_s() const override { return inner_->frame_interval_s(); }
  bool frames_wanted() const override { return inner_->frames_wanted(); }
  void on_world(const nlohmann::json& world) override {
    timed([&] { inner_->on_world(world); });
  }
  void on_frame(const nlohmann::json& frame) override {
    timed([&] { inner_->on_frame(frame); });
  }
  void on_event(const sim::Event& event) override {
    timed([&] { inner_->on_event(event); });
  }
  void on_progress(double fraction) override {
    timed([&] { inner_->on_progress(fraction); });
  }
  double seconds_inside() const { return seconds_inside_; }

 private:
  template <typename Call>
  void timed(Call call) {
    const auto start = Clock::now();
    call();
    seconds_inside_ += std::chrono::duration<double>(Clock::now() - start).count();
  }
  std::unique_ptr<sim::RunObserver> inner_;
  double seconds_inside_ = 0.0;
};

sim::RunConfig load_config(double speed) {
  sim::RunConfig config;
  config.scenario = sim::find_builtin_scenario("world1");
  config.robots = 8;
  config.duration_s = speed > 0 ? 120.0 : 1200.0;
  config.seed = 7;
  config.checkpoints_s = {config.duration_s};
  config.speed = speed;
  return config;
}

struct Measured {
  double wall_s = 0.0;
  double inside_observer_s = 0.0;
  long frames = 0;
  int fewest_frames = 0;
};

// Resident memory of this process, kB (Linux).
long resident_kb() {
  std::FILE* status = std::fopen("/proc/self/status", "r");
  if (!status) return 0;
  char line[256];
  long kb = 0;
  while (std::fgets(line, sizeof line, status))
    if (std::sscanf(line, "VmRSS: %ld kB", &kb) == 1) break;
  std::fclose(status);
  return kb;
}

// Runs `config` once with `viewer_count` WebSocket clients subscribed, and
// `stalled_count` more that subscribe and then never read a byte.
Measured run_watched_by(const sim::RunConfig& config, int viewer_count, std::int64_t run_id,
                        int stalled_count = 0, long* resident_growth_kb = nullptr) {
  auto hub = std::make_shared<LiveHub>();
  LiveTestServer server(hub, {}, 1);
  net::io_context client_io;
  std::vector<std::shared_ptr<Viewer>> viewers;
  for (int i = 0; i < viewer_count; ++i) {
    viewers.push_back(std::make_shared<Viewer>(client_io));
    viewers.back()->connect_and_subscribe(server.port(), run_id);
  }
  net::io_context stalled_io;  // never run: these clients read nothing
  std::vector<std::unique_ptr<websocket::stream<beast::tcp_stream>>> stalled;
  for (int i = 0; i < stalled_count; ++i) {
    stalled.push_back(std::make_unique<websocket::stream<beast::tcp_stream>>(stalled_io));
    auto& ws = *stalled.back();
    beast::get_lowest_layer(ws).connect(
        tcp::endpoint(net::ip::make_address("127.0.0.1"), server.port()));
    ws.handshake("127.0.0.1:" + std::to_string(server.port()), "/ws");
    ws.write(net::buffer(nlohmann::json{{"type", "subscribe"}, {"run", run_id}}.dump()));
  }
  viewer_count += stalled_count;  // for the subscription count below
  for (auto& viewer : viewers) viewer->start_reading();
  std::thread client_thread([&] { client_io.run(); });
  // Every subscription registered (or none wanted), then run.
  const auto give_up = Clock::now() + std::chrono::seconds(20);
  while (hub->subscriber_count() < std::size_t(viewer_count) && Clock::now() < give_up) {
    std::this_thread::yield();
  }
  EXPECT_EQ(hub->subscriber_count(), std::size_t(viewer_count));
  const long resident_before = resident_kb();
  TimedObserver observer(hub->run_started(run_id, 1));
  const auto result = sim::run(config, &observer);
  hub->run_finished(run_id, 1, {{"status", "succeeded"}});
  client_thread.join();  // every viewer stops after its "finished" status
  if (resident_growth_kb) *resident_growth_kb = resident_kb() - resident_before;
  viewer_count -= stalled_count;

  Measured measured;
  measured.wall_s = result.wall_s;
  measured.inside_observer_s = observer.seconds_inside();
  measured.fewest_frames = viewer_count > 0 ? 1 << 30 : 0;
  EXPECT_EQ(viewers.size(), std::size_t(viewer_count));
  for (const auto& viewer : viewers) {
    EXPECT_TRUE(viewer->finished());
    measured.frames += viewer->frames();
    measured.fewest_frames = std::min(measured.fewest_frames, viewer->frames());
  }
  return measured;
}

void report(const char* label, const sim::RunConfig& config, const Measured& alone,
            const Measured& watched, int viewers) {
  std::printf(
      "[load] %s: %d viewers, %d robots, %.0f s simulated at speed %g: unwatched %.3f s, "
      "watched %.3f s (%+.1f%%); worker time inside the hub %.1f ms (%.2f%% of the run); "
      "frames delivered %ld (%.0f/s in total, %.1f/s per client, fewest %d)\n",
      label, viewers, config.robots, config.duration_s, config.speed, alone.wall_s, watched.wall_s,
      100.0 * (watched.wall_s / alone.wall_s - 1.0), 1000.0 * watched.inside_observer_s,
      100.0 * watched.inside_observer_s / watched.wall_s, watched.frames,
      double(watched.frames) / watched.wall_s, double(watched.frames) / viewers / watched.wall_s,
      watched.fewest_frames);
}

constexpr int viewer_count = 200;

// Timings (slowdown, worker time inside the hub) are printed for the notes, not
// asserted: speed goals live in benchmarks, and this machine is shared.

// A live run is paced: watching it must not make it late.
TEST(LiveLoad, TwoHundredViewersOfAPacedRun) {
  const auto config = load_config(60.0);  // 120 s simulated in 2 s of wall time
  ASSERT_TRUE(config.scenario);
  const auto alone = run_watched_by(config, 0, 1);
  const auto watched = run_watched_by(config, viewer_count, 2);
  report("paced", config, alone, watched, viewer_count);
  EXPECT_GE(watched.fewest_frames, 1);
  EXPECT_LE(double(watched.frames) / viewer_count / watched.wall_s, 21.0);  // <= 20/s each
}

// 20 clients that subscribe and never read: their sessions keep a capped queue
// and one frame, so memory stays bounded and the 200 readers still get frames.
TEST(LiveLoad, TwoHundredViewersAndTwentyStalledClientsOfAPacedRun) {
  const auto config = load_config(60.0);
  const auto alone = run_watched_by(config, 0, 5);
  long growth_kb = 0;
  const auto watched = run_watched_by(config, viewer_count, 6, 20, &growth_kb);
  report("paced+stalled", config, alone, watched, viewer_count);
  std::printf(
      "[load] paced+stalled: 20 clients never read; resident memory grew %ld kB during the run\n",
      growth_kb);
  EXPECT_GE(watched.fewest_frames, 1);
  EXPECT_LT(growth_kb, 256 * 1024);  // bounded: far below what unbounded queues would take
}

// As fast as possible: the worker's own cost in the hub stays small; the rest of
// any slowdown is the network threads competing for this machine's two cores.
TEST(LiveLoad, TwoHundredViewersOfAnUnpacedRun) {
  const auto config = load_config(0.0);
  const auto alone = run_watched_by(config, 0, 3);
  const auto watched = run_watched_by(config, viewer_count, 4);
  report("unpaced", config, alone, watched, viewer_count);
  EXPECT_GE(watched.fewest_frames, 1);
}

}  // namespace
}  // namespace endoswarm::service
