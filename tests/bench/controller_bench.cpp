// One robot's full controller tick on a busy perception (8 blobs, both sonars
// echoing): glands, six networks, wander, reflex and pattern checks.
//   build/h-controller/tests/bench/bench_controller
#include <benchmark/benchmark.h>

#include "endoswarm/controller/controller.hpp"
#include "endoswarm/controller/params.hpp"

namespace {

using namespace endoswarm::controller;

Perception busy_perception() {
  Perception p;
  p.sonar_left_m = 0.9;
  p.sonar_right_m = 1.1;
  p.battery_fraction = 0.6;
  const Blob blobs[] = {{BlobKind::robot, -0.5, 0.9},   {BlobKind::beacon, -0.5, 0.9},
                        {BlobKind::rubbish, 0.4, 1.5},  {BlobKind::robot, 0.9, 2.0},
                        {BlobKind::charger, 1.2, 3.0},  {BlobKind::bin, -1.0, 4.0},
                        {BlobKind::rubbish, -0.1, 2.5}, {BlobKind::robot, 0.3, 4.5}};
  for (const Blob& b : blobs) p.blobs[p.blob_count++] = b;
  return p;
}

void BM_ControllerTick(benchmark::State& state) {
  Controller controller(default_params(), BodyLimits{}, 1);
  Perception p = busy_perception();
  for (auto _ : state) {
    // Alternate the distance a little so nothing is constant-folded.
    p.blobs[2].distance_m = 1.5 + 0.001 * static_cast<double>(state.iterations() % 7);
    Action a = controller.tick(p);
    benchmark::DoNotOptimize(a);
  }
}
BENCHMARK(BM_ControllerTick);

void BM_ControllerTickEmptyScene(benchmark::State& state) {
  Controller controller(default_params(), BodyLimits{}, 1);
  const Perception p;
  for (auto _ : state) {
    Action a = controller.tick(p);
    benchmark::DoNotOptimize(a);
  }
}
BENCHMARK(BM_ControllerTickEmptyScene);

}  // namespace

BENCHMARK_MAIN();
