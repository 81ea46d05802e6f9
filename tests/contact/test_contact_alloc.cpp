// The hot path allocates nothing: global operator new is counted around the calls.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "grains/contact/contact.h"
#include "grains/contact/validation.h"

namespace {
std::atomic<long> g_allocations{0};
}

// Sanitizer builds keep their own allocator hooks: count only in plain builds.
#if !defined(__SANITIZE_ADDRESS__)
void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
#define GRAINS_COUNTS_ALLOCATIONS 1
#endif

using namespace grains;
using namespace grains::contact;

TEST(ContactAlloc, CollideWallTriangleAllocateNothing) {
#ifndef GRAINS_COUNTS_ALLOCATIONS
  GTEST_SKIP() << "allocation counting is off under the sanitizers";
#else
  const auto cases = validation::random_cases(validation::Group::PolySuperellipsoid, 200, -0.05, 0.01, 9);
  std::vector<Vec3> warm(cases.size(), Vec3::Zero());
  set_log_nonconvergence(false);
  // The hot path takes the shapes' cached bounds (computing them allocates: once per shape).
  std::vector<Bound> ba, bb;
  for (const auto& k : cases) ba.push_back(bound(k.a())), bb.push_back(bound(k.b()));
  double sink = 0;
  const long before = g_allocations.load();
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const PosedShape a = cases[i].a(), b = cases[i].b();
    sink += collide(a, b, Options{}, &warm[i], &ba[i], &bb[i]).depth;
    sink += collide(a, b, Options{}, &warm[i], &ba[i], &bb[i]).depth;
    Options gjk;
    gjk.algorithm = Options::Algorithm::GJK;
    sink += collide(a, b, gjk, nullptr, &ba[i], &bb[i]).depth;
    sink += collide_plane(a, Vec3(0, 0, -0.5), Vec3(0, 0, 1)).depth;
    sink += collide_triangle(a, Vec3(-2, -2, -0.5), Vec3(2, -2, -0.5), Vec3(0, 2, -0.4), Options{}, nullptr, &ba[i]).depth;
    sink += collide_triangle(a, Vec3(0.3, -2, -2), Vec3(0.3, 2, -2), Vec3(0.35, 0, 2), Options{}, nullptr, &ba[i]).depth;
  }
  EXPECT_EQ(g_allocations.load() - before, 0);
  EXPECT_TRUE(std::isfinite(sink));
#endif
}
