// A bounded load test on loopback: 200 WebSocket clients (10 under the
// sanitizers) watch one real run, paced (as a live run is) and unpaced. Each
// reading client must get at least half the live rate of 20 frames/s; a paced run
// must not be made late by its viewers (under 1.5 times its unwatched time plus
// 0.5 s); slow clients that read nothing during the run must have been sent at
// most half a reader's frames. The frames per second, the slowdown against the
// same run unwatched and the worker's time inside the hub are printed (the 5%
// target lives in docs/live.md, not here: the machine is shared).
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <memory>
#include <thread>
#include <vector>

#include "endoswarm/sim/run.hpp"
#include "endoswarm/sim/scenario.hpp"
#include "sanitized_build.hpp"
#include "ws_test_support.hpp"
#include "ws_viewer.hpp"

namespace endoswarm::service {
namespace {

using Clock = std::chrono::steady_clock;
namespace beast = boost::beast;
namespace net = boost::asio;
namespace websocket = beast::websocket;
using tcp = net::ip::tcp;
using testing::LiveTestServer;
using testing::Viewer;

// Forwards to the hub's observer and adds up the time the worker spends in it.
class TimedObserver final : public sim::RunObserver {
 public:
  explicit TimedObserver(std::unique_ptr<sim::RunObserver> inner) : inner_(std::move(inner)) {}
  double frame_interval_s() const override { return inner_->frame_interval_s(); }
  bool frames_wanted() const override { return inner_->frames_wanted(); }
  void on_world(const sim::WorldView& world) override {
    timed([&] { inner_->on_world(world); });
  }
  void on_frame(const sim::Frame& frame) override {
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

constexpr bool sanitized = endoswarm::test::sanitized_build;

sim::RunConfig load_config(double speed, double paced_duration_s = 120.0) {
  sim::RunConfig config;
  config.scenario = sim::find_builtin_scenario("world1");
  config.robots = 8;
  // Unpaced, 1200 s take about 1 s in an optimised build; a quarter of that under
  // the sanitizers, where the simulation is several times slower.
  config.duration_s = speed > 0 ? paced_duration_s : sanitized ? 300.0 : 1200.0;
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
  int most_frames = 0;
  long frame_bytes = 0;
  // Of the clients that did not read during the run, once they read at last.
  int stalled_most_frames = 0;
  bool stalled_all_finished = true;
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
// `stalled_count` slow ones that subscribe, read nothing until the run has ended,
// then read everything they were sent.
Measured run_watched_by(const sim::RunConfig& config, int viewer_count, std::int64_t run_id,
                        int stalled_count = 0, long* resident_growth_kb = nullptr) {
  auto hub = std::make_shared<LiveHub>();
  LiveTestServer server(hub, {}, 1);
  net::io_context client_io;
  std::vector<std::shared_ptr<Viewer>> viewers, stalled;
  for (int i = 0; i < viewer_count; ++i) {
    viewers.push_back(std::make_shared<Viewer>(client_io));
    viewers.back()->connect_and_subscribe(server.port(), run_id);
  }
  for (int i = 0; i < stalled_count; ++i) {
    stalled.push_back(std::make_shared<Viewer>(client_io));
    stalled.back()->connect_and_subscribe(server.port(), run_id, true);
  }
  for (auto& viewer : viewers) viewer->start_reading();
  // Kept running while the stalled clients read nothing.
  auto work = net::make_work_guard(client_io);
  std::thread client_thread([&] { client_io.run(); });
  // Every subscription registered (or none wanted), then run.
  const auto subscriptions = std::size_t(viewer_count + stalled_count);
  const auto give_up = Clock::now() + std::chrono::seconds(20);
  while (hub->subscriber_count() < subscriptions && Clock::now() < give_up) {
    std::this_thread::yield();
  }
  EXPECT_EQ(hub->subscriber_count(), subscriptions);
  const long resident_before = resident_kb();
  TimedObserver observer(hub->run_started(run_id, 1));
  const auto result = sim::run(config, &observer);
  hub->run_finished(run_id, 1, {{"status", "succeeded"}});
  if (resident_growth_kb) *resident_growth_kb = resident_kb() - resident_before;
  for (auto& client : stalled) client->start_reading();
  work.reset();
  client_thread.join();  // every client stops after its "finished" status

  Measured measured;
  measured.wall_s = result.wall_s;
  measured.inside_observer_s = observer.seconds_inside();
  measured.fewest_frames = viewer_count > 0 ? 1 << 30 : 0;
  for (const auto& viewer : viewers) {
    EXPECT_TRUE(viewer->finished());
    measured.frames += viewer->frames();
    measured.frame_bytes += viewer->frame_bytes();
    measured.fewest_frames = std::min(measured.fewest_frames, viewer->frames());
    measured.most_frames = std::max(measured.most_frames, viewer->frames());
  }
  for (const auto& client : stalled) {
    measured.stalled_all_finished = measured.stalled_all_finished && client->finished();
    measured.stalled_most_frames = std::max(measured.stalled_most_frames, client->frames());
  }
  return measured;
}

void report(const char* label, const sim::RunConfig& config, const Measured& alone,
            const Measured& watched, int viewers) {
  std::printf(
      "[load] %s: %d viewers, %d robots, %.0f s simulated at speed %g: unwatched %.3f s, "
      "watched %.3f s (%+.1f%%); worker time inside the hub %.1f ms (%.2f%% of the run); "
      "frames delivered %ld (%.0f/s in total, %.1f/s per client, fewest %d, most %d, "
      "%.1f kB each)\n",
      label, viewers, config.robots, config.duration_s, config.speed, alone.wall_s, watched.wall_s,
      100.0 * (watched.wall_s / alone.wall_s - 1.0), 1000.0 * watched.inside_observer_s,
      100.0 * watched.inside_observer_s / watched.wall_s, watched.frames,
      double(watched.frames) / watched.wall_s, double(watched.frames) / viewers / watched.wall_s,
      watched.fewest_frames, watched.most_frames,
      watched.frames > 0 ? 1e-3 * double(watched.frame_bytes) / double(watched.frames) : 0.0);
}

// 200 viewers in an optimised build, the load the 5% target is stated for. A
// sanitizer build, whose job here is to see the same fan-out race-free and
// memory-safe, gets a twentieth of them: the network threads' work per frame and
// viewer is 10-20 times an optimised build's, and 20 viewers already made a
// paced run 2.2 times late at a load average of 7 (the worker starved of CPU,
// not waiting), which would measure the sanitizer, not the hub.
constexpr int viewer_count = sanitized ? 10 : 200;

// The live frame rate (docs/live.md: "at most 20 per second of wall time", the
// default of LiveHubOptions::frame_interval_s; world1 at 60x has 600 new states a
// second). Each viewer that reads is owed at least half of it: a slow reader's
// frames are coalesced, so it gets fewer only when the network threads cannot
// keep up with it.
constexpr double frames_per_s = 20.0;

void expect_every_reader_served(const Measured& watched) {
  EXPECT_GE(watched.fewest_frames, 0.5 * frames_per_s * watched.wall_s)
      << "a viewer got " << watched.fewest_frames << " frames in " << watched.wall_s << " s";
  // At most one frame per interval, plus the first (sent at once) and the
  // final state (sent when the run ends): 20 T + 2 frames in T seconds. A bound
  // on the rate alone fails a short run on those two (6 frames in 0.28 s).
  EXPECT_LE(double(watched.frames) / viewer_count, frames_per_s * watched.wall_s + 2.0)
      << "frames per viewer in " << watched.wall_s << " s";
}

// A paced run's wall time is set by its speed; its viewers must not make it late.
void expect_not_late(const Measured& alone, const Measured& watched) {
  EXPECT_LT(watched.wall_s, 1.5 * alone.wall_s + 0.5)
      << "unwatched " << alone.wall_s << " s, watched " << watched.wall_s << " s";
}

// A live run is paced: watching it must not make it late.
TEST(LiveLoad, TwoHundredViewersOfAPacedRun) {
  const auto config = load_config(60.0);  // 120 s simulated in 2 s of wall time
  ASSERT_TRUE(config.scenario);
  const auto alone = run_watched_by(config, 0, 1);
  const auto watched = run_watched_by(config, viewer_count, 2);
  report("paced", config, alone, watched, viewer_count);
  expect_every_reader_served(watched);
  expect_not_late(alone, watched);
}

// 20 slow clients that subscribe and read nothing until the run has ended. Their
// sessions keep the newest frame and a capped queue, so the readers are served as
// before and, reading at last, each slow client is sent only the frames that were
// already in its connection's buffers, then the newest one and the final status:
// far fewer than a reader got. The run lasts 4 s: its 80 frames of 2.3 kB
// overflow a slow client's buffers four times over.
TEST(LiveLoad, TwoHundredViewersAndTwentyStalledClientsOfAPacedRun) {
  const auto config = load_config(60.0, 240.0);
  const auto alone = run_watched_by(config, 0, 5);
  long growth_kb = 0;
  const auto watched = run_watched_by(config, viewer_count, 6, 20, &growth_kb);
  report("paced+stalled", config, alone, watched, viewer_count);
  std::printf(
      "[load] paced+stalled: 20 clients never read during the run, then got at most %d frames "
      "(a reader at most %d); resident memory grew %ld kB during the run\n",
      watched.stalled_most_frames, watched.most_frames, growth_kb);
  expect_every_reader_served(watched);
  expect_not_late(alone, watched);
  EXPECT_TRUE(watched.stalled_all_finished) << "a slow client did not get the final status";
  EXPECT_GE(watched.stalled_most_frames, 1);
  EXPECT_LE(watched.stalled_most_frames, watched.most_frames / 2)
      << "slow clients were sent every frame: their sessions queued instead of dropping";
}

// As fast as possible: every reader is still served at the live rate. The
// slowdown is printed, not bounded: it is the network threads competing with the
// worker for this machine's two cores, and swings by tens of percent between runs
// (docs/live.md).
TEST(LiveLoad, TwoHundredViewersOfAnUnpacedRun) {
  const auto config = load_config(0.0);
  const auto alone = run_watched_by(config, 0, 3);
  const auto watched = run_watched_by(config, viewer_count, 4);
  report("unpaced", config, alone, watched, viewer_count);
  expect_every_reader_served(watched);
}

}  // namespace
}  // namespace endoswarm::service
