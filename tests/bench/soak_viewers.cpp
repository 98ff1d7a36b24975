// Live viewers for the soak benchmark (tests/bench/soak): VIEWERS WebSocket
// clients of /ws on 127.0.0.1:PORT that subscribe to run RUN_ID, SLOW of them
// never reading, held for SECONDS; then prints the frames the readers got.
//   soak_viewers PORT RUN_ID VIEWERS SLOW SECONDS
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "server/ws_viewer.hpp"

int main(int argc, char** argv) {
  using endoswarm::service::testing::Viewer;
  if (argc != 6) {
    std::fprintf(stderr, "usage: soak_viewers PORT RUN_ID VIEWERS SLOW SECONDS\n");
    return 2;
  }
  const auto port = static_cast<unsigned short>(std::atoi(argv[1]));
  const long long run_id = std::atoll(argv[2]);
  const int viewers = std::atoi(argv[3]);
  const int slow = std::atoi(argv[4]);
  const int seconds = std::atoi(argv[5]);
  if (port == 0 || run_id <= 0 || viewers < 1 || viewers > 2000 || slow < 0 || slow > viewers ||
      seconds < 1 || seconds > 86400) {
    std::fprintf(stderr, "soak_viewers: arguments out of range\n");
    return 2;
  }
  try {
    boost::asio::io_context io;
    auto work = boost::asio::make_work_guard(io);
    std::vector<std::shared_ptr<Viewer>> all;
    for (int i = 0; i < viewers; ++i) {
      auto viewer = std::make_shared<Viewer>(io);
      viewer->connect_and_subscribe(port, run_id, i < slow);
      if (i >= slow) viewer->start_reading();
      all.push_back(std::move(viewer));
    }
    std::thread network([&io] { io.run(); });
    std::this_thread::sleep_for(std::chrono::seconds(seconds));
    long frames = 0, fewest = -1;
    for (int i = slow; i < viewers; ++i) {
      frames += all[std::size_t(i)]->frames();
      if (fewest < 0 || all[std::size_t(i)]->frames() < fewest)
        fewest = all[std::size_t(i)]->frames();
    }
    std::printf(
        "soak_viewers: %d viewers (%d never reading) for %d s: %ld frames read, fewest %ld\n",
        viewers, slow, seconds, frames, fewest);
    std::fflush(stdout);
    std::_Exit(0);  // the viewers' sockets close with the process
  } catch (const std::exception& error) {
    std::fprintf(stderr, "soak_viewers: %s\n", error.what());
    return 1;
  }
}
