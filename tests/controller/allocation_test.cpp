// A control tick allocates nothing: every heap allocation of the process is
// counted while `counting` is set, whichever way it is asked for (operator new,
// malloc, calloc, realloc, aligned allocation). Under a sanitizer the
// sanitizer's allocator reports each one through its malloc hook; otherwise
// this file (a translation unit of its own in controller_tests) interposes
// glibc's allocation functions.
#include <gtest/gtest.h>

#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <new>
#include <vector>

#include "endoswarm/controller/controller.hpp"
#include "endoswarm/controller/params.hpp"

#if defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer) || \
    __has_feature(memory_sanitizer)
#define ENDOSWARM_SANITIZED_ALLOCATOR 1
#endif
#endif
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define ENDOSWARM_SANITIZED_ALLOCATOR 1
#endif

namespace {
std::atomic<bool> counting{false};
std::atomic<long> allocations{0};

void count_allocation() {
  if (counting.load(std::memory_order_relaxed)) allocations.fetch_add(1);
}
// Keeps the optimiser from eliding an allocation whose memory is never used.
void keep(const void* p) {
  asm volatile("" : : "g"(p) : "memory");
}
}  // namespace

#ifdef ENDOSWARM_SANITIZED_ALLOCATOR
#include <sanitizer/allocator_interface.h>

namespace {
void on_malloc(const volatile void*, std::size_t) {
  count_allocation();
}
void on_free(const volatile void*) {}
const bool hooks_installed = __sanitizer_install_malloc_and_free_hooks(on_malloc, on_free) != 0;
}  // namespace
#else
extern "C" {
void* __libc_malloc(std::size_t size);
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* p, std::size_t size);
void* __libc_memalign(std::size_t alignment, std::size_t size);
void __libc_free(void* p);

void* malloc(std::size_t size) {
  count_allocation();
  return __libc_malloc(size);
}
void* calloc(std::size_t count, std::size_t size) {
  count_allocation();
  return __libc_calloc(count, size);
}
void* realloc(void* p, std::size_t size) {
  count_allocation();
  return __libc_realloc(p, size);
}
void* memalign(std::size_t alignment, std::size_t size) {
  count_allocation();
  return __libc_memalign(alignment, size);
}
void* aligned_alloc(std::size_t alignment, std::size_t size) {
  count_allocation();
  return __libc_memalign(alignment, size);
}
int posix_memalign(void** out, std::size_t alignment, std::size_t size) {
  count_allocation();
  void* p = __libc_memalign(alignment, size);
  if (p == nullptr) return ENOMEM;
  *out = p;
  return 0;
}
void free(void* p) {
  __libc_free(p);
}
}
namespace {
const bool hooks_installed = true;
}  // namespace
#endif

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
  // The counter does count: operator new (twice: the vector and its
  // elements), malloc, calloc, realloc and aligned new are each seen.
  ASSERT_TRUE(hooks_installed);
  counting = true;
  std::vector<int>* v = new std::vector<int>(10);
  void* m = std::malloc(24);
  void* z = std::calloc(3, 8);
  m = std::realloc(m, 4096);
  auto* aligned = new (std::align_val_t{64}) double[4];
  counting = false;
  keep(v);
  keep(m);
  keep(z);
  keep(aligned);
  ::operator delete[](aligned, std::align_val_t{64});
  std::free(z);
  std::free(m);
  delete v;
  EXPECT_EQ(allocations.load(), 6);
}

}  // namespace
}  // namespace endoswarm::controller
