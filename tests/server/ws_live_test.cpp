// The live WebSocket: subscribe → world then frames in order, a client that never
// reads does not hold up the producer, Origin and bearer-token checks, a client
// message over read_message_max, a finished run answered with its final state, and
// a first frame sent in one write with the upgrade request.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <numeric>
#include <thread>
#include <vector>

#include "endoswarm/sim/run.hpp"
#include "endoswarm/sim/scenario.hpp"
#include "service/frames.hpp"
#include "ws_test_support.hpp"
#include "ws_viewer.hpp"

namespace endoswarm::service {
namespace {

using testing::LiveTestClient;
using testing::LiveTestServer;
using testing::Viewer;
namespace net = boost::asio;
namespace websocket = boost::beast::websocket;
using Clock = std::chrono::steady_clock;

sim::WorldView small_world() {
  sim::WorldView world;
  world.arena_width_m = 10.0;
  world.arena_height_m = 8.0;
  world.bins.push_back({});
  world.bins[0].center_m = {1.0, 1.0};
  world.bins[0].size_m = 0.5;
  world.rubbish = {{2.0, 3.0}, {4.0, 5.0}};
  world.robots = 2;
  world.glands = {"boredom", "hunger"};
  return world;
}

// A frame of `robots` robots at simulated time t_s.
sim::Frame frame_at(double t_s, int robots) {
  sim::Frame frame;
  frame.t_s = t_s;
  frame.collected = static_cast<int>(t_s);
  frame.glands = {"boredom", "hunger"};
  for (int id = 0; id < robots; ++id) {
    sim::RobotFrame robot;
    robot.x_m = 1.0 + 0.01 * id + t_s;
    robot.y_m = 2.0;
    robot.theta_rad = 0.5;
    robot.beacon = id % 2 == 0;
    robot.battery = 0.9;
    robot.behaviour = controller::Fap::none;
    robot.concentration[0] = 0.25;
    robot.concentration[1] = 0.5;
    frame.robots.push_back(robot);
  }
  return frame;
}

LiveHubOptions fast_hub_options() {
  LiveHubOptions options;
  options.frame_interval_s = 0.0;  // every frame published: the tests count them
  options.progress_interval_s = 0.0;
  return options;
}

TEST(LiveWebSocket, SubscribeGetsWorldThenFramesInOrderThenFinished) {
  auto hub = std::make_shared<LiveHub>(fast_hub_options());
  LiveTestServer server(hub, {});
  LiveTestClient client;
  ASSERT_EQ(client.connect(server.port()), 101);
  client.send({{"type", "subscribe"}, {"run", 41}});
  ASSERT_TRUE(client.read_until("subscribed"));
  auto queued = client.read_until("status");
  ASSERT_TRUE(queued);
  EXPECT_EQ((*queued)["status"], "queued");
  EXPECT_TRUE(hub->run_watched(41));

  // The worker side, on its own thread, paced a little like a live run.
  std::thread worker([&] {
    auto observer = hub->run_started(41, 7);
    observer->on_world(small_world());
    for (int tick = 1; tick <= 40; ++tick) {
      observer->on_event({0.1 * tick, 0, sim::EventKind::pickup, true});
      observer->on_frame(frame_at(0.1 * tick, 2));
      observer->on_progress(tick / 40.0);
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    hub->run_finished(41, 7, {{"status", "succeeded"}, {"collected", 3}});
  });

  bool world_seen = false;
  double last_t_s = -1.0;
  int frames = 0, events = 0;
  std::optional<nlohmann::json> finished;
  while (auto message = client.read()) {
    const auto type = (*message)["type"].get<std::string>();
    if (type == "world") {
      EXPECT_EQ(frames, 0) << "world must come before every frame";
      EXPECT_EQ((*message)["run"], 41);
      EXPECT_EQ((*message)["robots"], 2);
      EXPECT_EQ((*message)["glands"].size(), 2u);
      world_seen = true;
    } else if (type == "frame") {
      EXPECT_TRUE(world_seen);
      const double t_s = (*message)["t_s"];
      EXPECT_GT(t_s, last_t_s);
      last_t_s = t_s;
      ASSERT_EQ((*message)["robots"].size(), 2u);
      EXPECT_DOUBLE_EQ((*message)["robots"][1]["hormones"]["hunger"], 0.5);
      ++frames;
    } else if (type == "event") {
      EXPECT_EQ((*message)["kind"], "pickup");
      ++events;
    } else if (type == "status" && (*message)["finished"] == true) {
      finished = message;
      break;
    }
  }
  worker.join();
  ASSERT_TRUE(finished);
  EXPECT_EQ((*finished)["status"], "succeeded");
  EXPECT_EQ((*finished)["result"]["collected"], 3);
  EXPECT_TRUE(world_seen);
  EXPECT_GE(frames, 5);  // frames may be coalesced, never reordered
  EXPECT_EQ(events, 40);
  EXPECT_FALSE(hub->run_watched(41));
}

TEST(LiveWebSocket, ClientThatNeverReadsDoesNotDelayTheWorker) {
  auto hub = std::make_shared<LiveHub>(fast_hub_options());
  LiveTestServer server(hub, {});
  // The stuck client asks for small socket buffers (its connection then holds
  // 25-45 kB, not 4 MB) and reads nothing until the run has ended.
  net::io_context stuck_io;
  auto stuck = std::make_shared<Viewer>(stuck_io);
  stuck->connect_and_subscribe(server.port(), 5, true);
  LiveTestClient reader;
  ASSERT_EQ(reader.connect(server.port()), 101);
  reader.send({{"type", "subscribe"}, {"run", 5}});
  ASSERT_TRUE(reader.read_until("status"));
  const auto give_up = Clock::now() + std::chrono::seconds(20);
  while (hub->subscriber_count() < 2 && Clock::now() < give_up) std::this_thread::yield();
  ASSERT_EQ(hub->subscriber_count(), 2u);

  // 300 frames of 8 robots, 2 kB each: 600 kB, more than ten times what the stuck
  // client's connection holds, yet cheap to build, serialise and parse even at
  // -O0 under the sanitizers, so that a call's own work stays small beside the
  // waits it must not do.
  constexpr int frame_count = 300;
  std::vector<sim::Frame> frames;
  for (int i = 1; i <= frame_count; ++i) frames.push_back(frame_at(0.1 * i, 8));
  // What on_frame must do once per frame, timed on its own: serialising one.
  std::vector<double> serialise_s;
  FrameJson frame_json;
  for (int i = 0; i < 9; ++i) {
    const auto before = Clock::now();
    const auto text = frame_json.update(frames[i]).dump();
    serialise_s.push_back(std::chrono::duration<double>(Clock::now() - before).count());
  }

  // The worker, on its own thread as in a real run, while the reader reads.
  std::vector<double> call_s;
  std::thread worker([&] {
    auto observer = hub->run_started(5, 1);
    observer->on_world(small_world());
    for (const auto& frame : frames) {
      const auto before = Clock::now();
      observer->on_frame(frame);
      call_s.push_back(std::chrono::duration<double>(Clock::now() - before).count());
    }
    hub->run_finished(5, 1, {{"status", "succeeded"}});
  });

  // The reading client is not held up by the stuck one: it sees the newest frame,
  // then the end.
  double reader_last_t_s = 0.0;
  int reader_frames = 0;
  bool reader_finished = false;
  while (auto message = reader.read()) {
    if ((*message)["type"] == "frame") {
      ++reader_frames;
      reader_last_t_s = (*message)["t_s"];
    }
    if ((*message)["type"] == "status" && (*message)["finished"] == true) {
      reader_finished = true;
      break;
    }
  }

  // The stuck client, reading at last, gets a few frames and the newest one, not
  // all 300 (stale frames were replaced, not queued). Had on_frame waited for it,
  // these reads free the worker.
  stuck->start_reading();
  stuck_io.run_for(std::chrono::seconds(10));
  worker.join();

  const auto median = [](std::vector<double> times) {
    std::nth_element(times.begin(), times.begin() + times.size() / 2, times.end());
    return times[times.size() / 2];
  };
  ASSERT_EQ(call_s.size(), std::size_t(frame_count));
  const double serialise = median(serialise_s);
  const double typical_call = median(call_s);
  const double slowest_call = *std::max_element(call_s.begin(), call_s.end());
  std::printf(
      "on_frame: slowest call %.2f ms, median %.2f ms, %d calls in %.3f s; serialising a frame "
      "%.2f ms; the reader got %d frames, the stuck client %d\n",
      1e3 * slowest_call, 1e3 * typical_call, frame_count,
      std::accumulate(call_s.begin(), call_s.end(), 0.0), 1e3 * serialise, reader_frames,
      stuck->frames());

  // Each on_frame is a serialisation plus pointer swaps and posts, never a wait.
  // A call that waited for the stuck client would wait until the reader, which
  // needs the run's end, gave up (10 s); its slowest call stays within a quarter
  // second of a serialisation (five frame intervals at 20 frames/s; scheduling
  // delays on the shared 2-core machine were under 50 ms, even under the
  // sanitizers). A typical call, with no more than half a frame interval (25 ms)
  // beyond its serialisation, has waited for nothing either (a call that sleeps
  // 50 ms fails here).
  EXPECT_LT(slowest_call, serialise + 0.25);
  EXPECT_LT(typical_call, serialise + 0.025);
  EXPECT_TRUE(reader_finished) << "the reader never saw the run end";
  EXPECT_DOUBLE_EQ(reader_last_t_s, 0.1 * frame_count);
  EXPECT_TRUE(stuck->finished()) << "the stuck client never got the run's end";
  EXPECT_GE(stuck->frames(), 1);
  EXPECT_LT(stuck->frames(), frame_count / 2);
  EXPECT_DOUBLE_EQ(stuck->last_t_s(), 0.1 * frame_count);
}

TEST(LiveWebSocket, ForeignOriginIsRefusedWith403) {
  auto hub = std::make_shared<LiveHub>(fast_hub_options());
  LiveSessionOptions options;
  options.allowed_origins = {"http://lab.example:3000"};
  LiveTestServer server(hub, options);
  const auto own = "http://127.0.0.1:" + std::to_string(server.port());

  LiveTestClient foreign, same, listed, no_origin;
  EXPECT_EQ(foreign.connect(server.port(), "/ws", "http://evil.example"), 403);
  EXPECT_EQ(same.connect(server.port(), "/ws", own), 101);
  EXPECT_EQ(listed.connect(server.port(), "/ws", "http://lab.example:3000"), 101);
  EXPECT_EQ(no_origin.connect(server.port(), "/ws"), 101);
}

// DNS rebinding: a page of http://evil.example:PORT whose name resolves to
// 127.0.0.1 sends an Origin that matches its own Host header. The origin is
// checked against the address the connection reached (and localhost), never
// against Host.
TEST(LiveWebSocket, AnOriginMatchingItsOwnHostHeaderIsStillRefused) {
  auto hub = std::make_shared<LiveHub>(fast_hub_options());
  LiveTestServer server(hub, LiveSessionOptions{});
  const auto port = std::to_string(server.port());
  LiveTestClient rebound, rebound_https, localhost, loopback_v6_name, own;
  EXPECT_EQ(rebound.connect(server.port(), "/ws", "http://evil.example:" + port, "",
                            "evil.example:" + port),
            403);
  EXPECT_EQ(rebound_https.connect(server.port(), "/ws", "https://evil.example:" + port, "",
                                  "evil.example:" + port),
            403);
  // What a browser on this machine shows for the dashboard served here.
  EXPECT_EQ(localhost.connect(server.port(), "/ws", "http://localhost:" + port, "",
                              "localhost:" + port),
            101);
  EXPECT_EQ(own.connect(server.port(), "/ws", "http://127.0.0.1:" + port, "",
                        "evil.example:" + port),
            101);
  // The right name with another port is another origin.
  EXPECT_EQ(loopback_v6_name.connect(server.port(), "/ws", "http://localhost:1", "",
                                     "localhost:1"),
            403);
}

TEST(LiveOrigins, AreTheAddressReachedAndTheLoopbackNamesWithItsPort) {
  namespace ip = boost::asio::ip;
  const auto bound = own_origins(ip::tcp::endpoint(ip::make_address("192.0.2.7"), 8080));
  EXPECT_THAT(bound, ::testing::IsSupersetOf({"http://192.0.2.7:8080", "https://192.0.2.7:8080",
                                              "http://localhost:8080", "http://127.0.0.1:8080",
                                              "http://[::1]:8080"}));
  EXPECT_THAT(bound, ::testing::Not(::testing::Contains("http://localhost")));
  EXPECT_EQ(bound.size(), 8u);
  const auto v6 = own_origins(ip::tcp::endpoint(ip::make_address("::ffff:10.0.0.2"), 80));
  EXPECT_THAT(v6, ::testing::IsSupersetOf({"http://10.0.0.2:80", "http://10.0.0.2",
                                           "https://10.0.0.2:80", "http://localhost"}));
  const auto v6_only = own_origins(ip::tcp::endpoint(ip::make_address("fd00::5"), 9000));
  EXPECT_THAT(v6_only, ::testing::Contains("http://[fd00::5]:9000"));
}

TEST(LiveWebSocket, TokenIsEnforcedWhenSet) {
  auto hub = std::make_shared<LiveHub>(fast_hub_options());
  LiveSessionOptions options;
  options.token = "s3cret-token";
  LiveTestServer server(hub, options);

  LiveTestClient none, wrong, header, query;
  EXPECT_EQ(none.connect(server.port()), 401);
  EXPECT_EQ(wrong.connect(server.port(), "/ws", "", "Bearer nope"), 403);
  EXPECT_EQ(header.connect(server.port(), "/ws", "", "Bearer s3cret-token"), 101);
  EXPECT_EQ(query.connect(server.port(), "/ws?token=s3cret-token"), 101);
  query.send({{"type", "subscribe"}, {"lifecycle", true}});
  EXPECT_TRUE(query.read_until("subscribed"));
}

TEST(LiveWebSocket, AMessageOverReadMessageMaxClosesTheConnection) {
  auto hub = std::make_shared<LiveHub>(fast_hub_options());
  LiveSessionOptions options;
  options.read_message_max = 1024;
  LiveTestServer server(hub, options);

  // Just under the limit: an ordinary (if padded) message, answered.
  LiveTestClient small;
  ASSERT_EQ(small.connect(server.port()), 101);
  small.send({{"type", "subscribe"}, {"lifecycle", true}, {"pad", std::string(900, 'x')}});
  EXPECT_TRUE(small.read_until("subscribed"));

  // Over it: the server closes with 1009 (message too big) and answers nothing.
  LiveTestClient big;
  ASSERT_EQ(big.connect(server.port()), 101);
  big.send({{"type", "subscribe"}, {"lifecycle", true}, {"pad", std::string(2000, 'x')}});
  EXPECT_FALSE(big.read_until("subscribed"));
  // The read ends with the close frame (error::closed), or, when the server's
  // teardown has already closed the socket by the time the client's own
  // teardown shuts it down, with ENOTCONN from that shutdown; either way the
  // close frame arrived, with its code.
  EXPECT_TRUE(big.last_error() == websocket::error::closed ||
              big.last_error() == boost::system::errc::not_connected)
      << big.last_error().message();
  EXPECT_EQ(big.close_code(), websocket::close_code::too_big);
}

TEST(LiveWebSocket, FinishedRunIsAnsweredWithItsFinalState) {
  auto options = fast_hub_options();
  options.find_run = [](std::int64_t run_id) -> std::optional<nlohmann::json> {
    if (run_id != 9) return std::nullopt;
    return nlohmann::json{{"id", 9}, {"status", "succeeded"}, {"collected", 12}};
  };
  auto hub = std::make_shared<LiveHub>(options);
  LiveTestServer server(hub, {});
  LiveTestClient client;
  ASSERT_EQ(client.connect(server.port()), 101);
  client.send({{"type", "subscribe"}, {"run", 9}});
  auto status = client.read_until("status");
  ASSERT_TRUE(status);
  EXPECT_EQ((*status)["finished"], true);
  EXPECT_EQ((*status)["result"]["collected"], 12);

  client.send({{"type", "subscribe"}, {"run", 10}});
  auto error = client.read_until("error");
  ASSERT_TRUE(error);
  EXPECT_NE((*error)["message"].get<std::string>().find("10"), std::string::npos);

  client.send({{"type", "subscribe"}});
  EXPECT_TRUE(client.read_until("error"));
}

// A client may send its first frame right behind the upgrade request: the HTTP
// server has read it with the request, and the session must still answer it.
TEST(LiveWebSocket, AFrameSentWithTheUpgradeRequestIsAnswered) {
  auto hub = std::make_shared<LiveHub>(fast_hub_options());
  LiveTestServer server(hub, {});
  testing::LoopbackConnection connection(server.port());
  connection.write(testing::websocket_upgrade_request(server.port()) +
                   testing::masked_text_frame(R"({"type":"subscribe","lifecycle":true})"));
  const auto handshake = connection.read_response();
  ASSERT_TRUE(handshake);
  EXPECT_EQ(handshake->result_int(), 101);
  EXPECT_EQ((*handshake)[boost::beast::http::field::sec_websocket_accept],
            "s3pPLMBiTxaQ9kYGzzhZRbK+xOo=");
  const auto answer = connection.read_text_frame();
  ASSERT_TRUE(answer);
  EXPECT_EQ(nlohmann::json::parse(*answer),
            nlohmann::json({{"type", "subscribed"}, {"lifecycle", true}}));
}

TEST(LiveWebSocket, LifecycleAndExperimentSubscribersSeeChanges) {
  auto hub = std::make_shared<LiveHub>(fast_hub_options());
  LiveTestServer server(hub, {});
  LiveTestClient lifecycle, experiment;
  ASSERT_EQ(lifecycle.connect(server.port()), 101);
  ASSERT_EQ(experiment.connect(server.port()), 101);
  lifecycle.send({{"type", "subscribe"}, {"lifecycle", true}});
  ASSERT_TRUE(lifecycle.read_until("subscribed"));
  experiment.send({{"type", "subscribe"}, {"experiment", 3}});
  ASSERT_TRUE(experiment.read_until("subscribed"));

  { auto observer = hub->run_started(30, 3); }
  hub->run_finished(30, 3, {{"status", "succeeded"}});
  hub->experiment_changed(3, {{"status", "succeeded"}, {"progress", {{"runs_done", 1}}}});

  auto started = lifecycle.read_until("status");
  ASSERT_TRUE(started);
  EXPECT_EQ((*started)["run"], 30);
  EXPECT_EQ((*started)["status"], "running");
  auto ended = lifecycle.read_until("status");
  ASSERT_TRUE(ended);
  EXPECT_EQ((*ended)["finished"], true);
  // The experiment's subscriber sees its run start and end, then its own change.
  auto run_started = experiment.read_until("status");
  ASSERT_TRUE(run_started);
  EXPECT_EQ((*run_started)["run"], 30);
  EXPECT_EQ((*run_started)["status"], "running");
  auto run_ended = experiment.read_until("status");
  ASSERT_TRUE(run_ended);
  EXPECT_EQ((*run_ended)["run"], 30);
  EXPECT_EQ((*run_ended)["finished"], true);
  auto progress = experiment.read_until("status");
  ASSERT_TRUE(progress);
  EXPECT_FALSE(progress->contains("run"));
  EXPECT_EQ((*progress)["experiment"], 3);
  EXPECT_EQ((*progress)["finished"], true);
  EXPECT_EQ((*progress)["progress"]["runs_done"], 1);
}

// set_speed over a real socket: a paced world1 run (submitted at 2x) simulated by
// sim::run with the hub's observer. Its viewer's set_speed is acknowledged to the
// run's viewers, then the run simulates at the new speed: 60 s of it take 30 s at
// 2x and about 2 s at 32x. Out-of-range speeds, a run not subscribed to and an
// unpaced run are refused with an error naming why, and change nothing.
TEST(LiveWebSocket, SetSpeedChangesAPacedRunsPacing) {
  auto hub = std::make_shared<LiveHub>();
  LiveTestServer server(hub, {});
  LiveTestClient client;
  ASSERT_EQ(client.connect(server.port()), 101);
  client.send({{"type", "subscribe"}, {"run", 51}});
  ASSERT_TRUE(client.read_until("subscribed"));

  sim::RunConfig config;
  config.scenario = sim::find_builtin_scenario("world1");
  config.robots = 3;
  config.duration_s = 60.0;
  config.seed = 3;
  config.checkpoints_s = {60.0};
  config.speed = 2.0;
  std::atomic<bool> cancel{false};
  const auto start = Clock::now();
  std::atomic<double> run_wall_s{0.0};
  std::thread worker([&] {
    auto observer = hub->run_started(51, 9);
    sim::run(config, observer.get(), &cancel);
    run_wall_s = std::chrono::duration<double>(Clock::now() - start).count();
    hub->run_finished(51, 9, {{"status", "succeeded"}});
  });
  ASSERT_TRUE(client.read_until("frame"));

  // Refused: out of range, not a number, a run this connection does not watch.
  for (const nlohmann::json& speed : {nlohmann::json(0.01), nlohmann::json(65.0), nlohmann::json("fast")}) {
    client.send({{"type", "set_speed"}, {"run", 51}, {"speed", speed}});
    const auto error = client.read_until("error");
    ASSERT_TRUE(error) << speed;
    EXPECT_NE((*error)["message"].get<std::string>().find("/speed"), std::string::npos) << *error;
  }
  client.send({{"type", "set_speed"}, {"run", 52}, {"speed", 4.0}});
  const auto not_watched = client.read_until("error");
  ASSERT_TRUE(not_watched);
  EXPECT_NE((*not_watched)["message"].get<std::string>().find("subscribe to run 52"), std::string::npos);

  // Accepted: acknowledged to the viewers, then honoured.
  client.send({{"type", "set_speed"}, {"run", 51}, {"speed", 32.0}});
  const auto acknowledged = client.read_until("speed");
  ASSERT_TRUE(acknowledged);
  EXPECT_EQ((*acknowledged)["run"], 51);
  EXPECT_DOUBLE_EQ((*acknowledged)["speed"], 32.0);
  // The simulated time of frames over about one wall second after the change.
  double first_t = -1.0, last_t = -1.0;
  Clock::time_point first_wall{}, last_wall{};
  bool finished = false;
  while (auto message = client.read()) {
    const auto type = (*message)["type"].get<std::string>();
    if (type == "frame") {
      const double t_s = (*message)["t_s"];
      if (first_t < 0) first_t = t_s, first_wall = Clock::now();
      last_t = t_s, last_wall = Clock::now();
    } else if (type == "status" && (*message)["finished"] == true) {
      finished = true;
      break;
    }
  }
  worker.join();
  ASSERT_TRUE(finished);
  const double wall_s = std::chrono::duration<double>(last_wall - first_wall).count();
  ASSERT_GT(wall_s, 0.2);
  const double rate = (last_t - first_t) / wall_s;
  std::printf("set_speed 32: %.1f simulated s per wall s; the whole run took %.2f s\n", rate,
              run_wall_s.load());
  // Never faster than asked; far faster than the 2x it was submitted with (the
  // simulation itself needs a few ms per simulated second of three robots).
  EXPECT_LE(rate, 32.0 * 1.15);
  EXPECT_GE(rate, 8.0);
  EXPECT_LT(run_wall_s.load(), 15.0) << "at 2x the run would take 30 s";

  // An unpaced run's speed cannot be set (a viewer must not slow a sweep down).
  LiveTestClient second;
  ASSERT_EQ(second.connect(server.port()), 101);
  second.send({{"type", "subscribe"}, {"run", 53}});
  ASSERT_TRUE(second.read_until("subscribed"));
  auto observer = hub->run_started(53, 9);
  EXPECT_DOUBLE_EQ(observer->speed(0.0), 0.0);  // the first tick's question
  second.send({{"type", "set_speed"}, {"run", 53}, {"speed", 4.0}});
  const auto unpaced = second.read_until("error");
  ASSERT_TRUE(unpaced);
  EXPECT_NE((*unpaced)["message"].get<std::string>().find("as fast as possible"), std::string::npos);
  EXPECT_DOUBLE_EQ(observer->speed(0.0), 0.0);
  hub->run_finished(53, 9, {{"status", "succeeded"}});
}

// A paced world1 run simulated by sim::run with the hub's observer, for the pause tests.
struct PacedRun {
  PacedRun(LiveHub& hub, std::int64_t run_id, double speed) : hub_(hub), run_id_(run_id) {
    config.scenario = sim::find_builtin_scenario("world1");
    config.robots = 3;
    config.duration_s = 600.0;
    config.seed = 5;
    config.checkpoints_s = {600.0};
    config.speed = speed;
    worker = std::thread([this] {
      auto observer = hub_.run_started(run_id_, 9);
      sim::run(config, observer.get(), &cancel);
      hub_.run_finished(run_id_, 9, {{"status", "cancelled"}});
    });
  }
  ~PacedRun() { stop(); }
  void stop() {
    cancel = true;
    if (worker.joinable()) worker.join();
  }
  // The scenario's tick, as its document states it (world1: 0.1 s).
  double tick_s() const {
    return sim::scenario_document(*config.scenario)["timing"]["tick_s"].get<double>();
  }

  LiveHub& hub_;
  std::int64_t run_id_;
  sim::RunConfig config;
  std::atomic<bool> cancel{false};
  std::thread worker;
};

// Reads until the run is held: the "paused" message and the frame of that
// moment (they travel apart, in either order). Returns the held t_s.
std::optional<double> read_paused(LiveTestClient& client) {
  std::optional<double> paused_t, last_frame_t;
  while (auto message = client.read()) {
    const auto type = (*message)["type"].get<std::string>();
    if (type == "frame") last_frame_t = (*message)["t_s"].get<double>();
    if (type == "paused") paused_t = (*message)["t_s"].get<double>();
    if (paused_t && last_frame_t && std::abs(*paused_t - *last_frame_t) < 1e-9) return paused_t;
  }
  return std::nullopt;
}

// Pause, step and resume over a real socket: a paused run's worker waits (no
// frame moves on), each step lets exactly one tick through and its frame
// arrives at once (inside the hub's 50 ms frame interval), resume lets the run
// go on. Steps without a pause, a run not watched and a run id that is no
// integer are refused with a message saying why.
TEST(LiveWebSocket, PauseHoldsTheRunAndEachStepSendsExactlyOneTick) {
  auto hub = std::make_shared<LiveHub>();
  LiveTestServer server(hub, {});
  LiveTestClient client;
  ASSERT_EQ(client.connect(server.port()), 101);
  client.send({{"type", "subscribe"}, {"run", 61}});
  ASSERT_TRUE(client.read_until("subscribed"));
  PacedRun run(*hub, 61, 2.0);
  ASSERT_TRUE(client.read_until("frame"));

  client.send({{"type", "step"}, {"run", 61}});
  auto error = client.read_until("error");
  ASSERT_TRUE(error);
  EXPECT_THAT((*error)["message"].get<std::string>(), ::testing::HasSubstr("is not paused"));
  client.send({{"type", "pause"}, {"run", 62}});
  error = client.read_until("error");
  ASSERT_TRUE(error);
  EXPECT_THAT((*error)["message"].get<std::string>(), ::testing::HasSubstr("subscribe to run 62"));
  client.send({{"type", "pause"}, {"run", "61"}});
  error = client.read_until("error");
  ASSERT_TRUE(error);
  EXPECT_EQ((*error)["message"], "/run must be an integer run id");

  client.send({{"type", "pause"}, {"run", 61}});
  const auto held_t = read_paused(client);
  ASSERT_TRUE(held_t);
  const double tick_s = run.tick_s();
  // Each step: one frame, exactly one tick on. A run that did not wait (or a
  // step that let two ticks through) would show a later time.
  for (int step = 1; step <= 3; ++step) {
    const auto sent = Clock::now();
    client.send({{"type", "step"}, {"run", 61}});
    const auto frame = client.read_until("frame");
    ASSERT_TRUE(frame);
    const double waited_ms = std::chrono::duration<double, std::milli>(Clock::now() - sent).count();
    EXPECT_NEAR((*frame)["t_s"].get<double>(), *held_t + step * tick_s, 1e-9) << "step " << step;
    std::printf("step %d: t_s %.1f -> frame in %.1f ms\n", step, (*frame)["t_s"].get<double>(),
                waited_ms);
  }

  client.send({{"type", "resume"}, {"run", 61}});
  const auto resumed = client.read_until("resumed");
  ASSERT_TRUE(resumed);
  EXPECT_EQ((*resumed)["reason"], "viewer");
  // Running again: frames move past the stepped time.
  const auto later = client.read_until("frame");
  ASSERT_TRUE(later);
  EXPECT_GT((*later)["t_s"].get<double>(), *held_t + 3 * tick_s + 1e-9);
  client.send({{"type", "resume"}, {"run", 61}});
  error = client.read_until("error");
  ASSERT_TRUE(error);
  EXPECT_THAT((*error)["message"].get<std::string>(), ::testing::HasSubstr("is not paused"));
}

// A pause is bounded: past LiveHubOptions::max_pause_s the run resumes by itself
// and tells its viewers so; and a paused run whose last viewer leaves goes on at
// once (nobody is left to resume it).
TEST(LiveWebSocket, APauseEndsByItselfAfterItsLimitOrWhenNobodyWatches) {
  LiveHubOptions options;
  options.max_pause_s = 0.5;
  auto hub = std::make_shared<LiveHub>(options);
  LiveTestServer server(hub, {});
  LiveTestClient client;
  ASSERT_EQ(client.connect(server.port()), 101);
  client.send({{"type", "subscribe"}, {"run", 71}});
  ASSERT_TRUE(client.read_until("subscribed"));
  PacedRun run(*hub, 71, 4.0);
  ASSERT_TRUE(client.read_until("frame"));
  const auto paused_at = Clock::now();
  client.send({{"type", "pause"}, {"run", 71}});
  const auto held_t = read_paused(client);
  ASSERT_TRUE(held_t);
  const auto resumed = client.read_until("resumed");
  ASSERT_TRUE(resumed);
  EXPECT_EQ((*resumed)["reason"], "time limit");
  EXPECT_GE(std::chrono::duration<double>(Clock::now() - paused_at).count(), 0.5);
  const auto later = client.read_until("frame");
  ASSERT_TRUE(later);
  EXPECT_GT((*later)["t_s"].get<double>(), *held_t);

  // Paused again, then the only viewer goes: the worker does not wait for it
  // (under the default 10-minute limit), as a viewer arriving later sees.
  auto second_hub = std::make_shared<LiveHub>();
  LiveTestServer second_server(second_hub, {});
  PacedRun paced(*second_hub, 72, 8.0);
  std::optional<double> second_held;
  {
    LiveTestClient viewer;
    ASSERT_EQ(viewer.connect(second_server.port()), 101);
    viewer.send({{"type", "subscribe"}, {"run", 72}});
    ASSERT_TRUE(viewer.read_until("subscribed"));
    ASSERT_TRUE(viewer.read_until("frame"));
    viewer.send({{"type", "pause"}, {"run", 72}});
    second_held = read_paused(viewer);
    ASSERT_TRUE(second_held);
  }  // the connection closes
  const auto left = Clock::now();
  while (second_hub->subscriber_count() > 0 && Clock::now() - left < std::chrono::seconds(10))
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  ASSERT_EQ(second_hub->subscriber_count(), 0u);
  LiveTestClient late;
  ASSERT_EQ(late.connect(second_server.port()), 101);
  late.send({{"type", "subscribe"}, {"run", 72}});
  ASSERT_TRUE(late.read_until("subscribed"));
  bool moved_on = false;
  while (auto frame = late.read_until("frame"))
    if ((*frame)["t_s"].get<double>() > *second_held + 1e-9) {
      moved_on = true;
      break;
    }
  EXPECT_TRUE(moved_on);
}

}  // namespace
}  // namespace endoswarm::service
