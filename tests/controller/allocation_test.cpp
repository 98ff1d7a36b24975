// A control tick allocates nothing: the global operator new is replaced in this
// file (it is part of the controller_tests executable) to count allocations
// while `counting` is set.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "endoswarm/controller/controller.hpp"
#include "endoswarm/controller/params.hpp"

namespace {
std::atomic<bool> counting{false};
std::atomic<long> allocations{0};

void* allocate(std::size_t size) {
  if (counting.load(std::memory_order_relaxed)) allocations.fetch_add(1);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
}  // namespace

void* operator new(std::size_t size) {
  return allocate(size);
}
void* operator new[](std::size_t size) {
  return allocate(size);
}
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  try {
    return allocate(size);
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](std::size_t size, const std::nothrow_t& tag) noexcept {
  return operator new(size, tag);
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}

namespace endoswarm::controller {
namespace {

TEST(Allocation, ThousandTicksAllocateNothing) {
  Controller c(default_params(), BodyLimits{}, 17);
  // A busy scene: obstacles, neighbours, targets, and a pickup cycle.
  Perception p;
  p.sonar_left_m = 0.7;
  p.sonar_right_m = 1.1;
  p.battery_fraction = 0.25;
  const Blob blobs[] = {{BlobKind::rubbish, 0.2, 0.3},  {BlobKind::robot, -0.5, 0.8},
                        {BlobKind::beacon, -0.5, 0.8},  {BlobKind::robot, 0.9, 2.0},
                        {BlobKind::charger, 1.2, 3.0},  {BlobKind::bin, -1.0, 4.0},
                        {BlobKind::rubbish, -0.1, 2.5}, {BlobKind::robot, 0.3, 4.5}};
  for (const Blob& b : blobs) p.blobs[p.blob_count++] = b;

  allocations = 0;
  counting = true;
  double sum = 0.0;
  for (int t = 0; t < 1000; ++t) {
    p.carrying = (t / 100) % 2 == 1;
    p.last_gripper = t % 7 == 0 ? AttemptOutcome::failed : AttemptOutcome::none;
    const Action a = c.tick(p);
    sum += a.left_wheel_mps;
  }
  counting = false;
  EXPECT_EQ(allocations.load(), 0);
  EXPECT_TRUE(std::isfinite(sum));
  // The counter does count: a vector allocation is seen.
  counting = true;
  std::vector<int>* v = new std::vector<int>(10);
  counting = false;
  delete v;
  EXPECT_EQ(allocations.load(), 2);
}

}  // namespace
}  // namespace endoswarm::controller
