// grains/dem/comm.h over every rank of an mpirun (1, 2 and 3 ranks in ctest; plain, one
// rank, too): each collective's result on every rank, the buffers it reuses and what its
// statistics count. Every rank runs every test; a test uses EXPECT (not ASSERT) before a
// collective, so that a failure on one rank cannot leave the others waiting in it.
#include <gtest/gtest.h>

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "grains/dem/comm.h"

using namespace grains::dem;

namespace {

// The bytes rank `from` sends to rank `to` in exchange `round`: a length that differs per
// pair (empty for some) and content that names the pair.
std::vector<char> payload(int from, int to, int round) {
  int n = (from + 2 * to + round) % 4 == 0 ? 0 : 1 + (37 * from + 11 * to + 101 * round) % 300;
  std::vector<char> b(n);
  for (int i = 0; i < n; ++i) b[i] = static_cast<char>(from * 31 + to * 7 + round * 3 + i);
  return b;
}

}  // namespace

TEST(MpiComm, RanksAreTheLaunchers) {
  Comm& c = process_comm();
  EXPECT_TRUE(built_with_mpi());
  EXPECT_EQ(c.size(), launcher_ranks());
  EXPECT_GE(c.rank(), 0);
  EXPECT_LT(c.rank(), c.size());
  // Every rank has a different rank number.
  std::vector<std::int64_t> seen(c.size(), 0);
  seen[c.rank()] = 1;
  c.sum(seen.data(), c.size());
  for (int r = 0; r < c.size(); ++r) EXPECT_EQ(seen[r], 1) << "rank " << r;
}

TEST(MpiComm, MaxMinSumOverRanks) {
  Comm& c = process_comm();
  const int p = c.size(), me = c.rank();
  double v[3] = {static_cast<double>(me), -0.5 * me, me == p - 1 ? 1e300 : -1e300};
  double w[3] = {v[0], v[1], v[2]};
  c.max(v, 3);
  c.min(w, 3);
  EXPECT_EQ(v[0], p - 1);
  EXPECT_EQ(v[1], 0);
  EXPECT_EQ(v[2], 1e300);
  EXPECT_EQ(w[0], 0);
  EXPECT_EQ(w[1], -0.5 * (p - 1));
  EXPECT_EQ(w[2], p == 1 ? 1e300 : -1e300);
  // Integer sums are exact however large (ExactSum's limbs): 2^60 + rank on each rank.
  std::int64_t s[3] = {(std::int64_t{1} << 60) + me, -me, 1};
  c.sum(s, 3);
  EXPECT_EQ(s[0], (std::int64_t{1} << 60) * p + std::int64_t{p} * (p - 1) / 2);
  EXPECT_EQ(s[1], -std::int64_t{p} * (p - 1) / 2);
  EXPECT_EQ(s[2], p);
  // No values: still a collective every rank goes through.
  c.max(v, 0);
  c.sum(s, 0);
}

TEST(MpiComm, BroadcastFromEachRoot) {
  Comm& c = process_comm();
  const int p = c.size(), me = c.rank();
  for (int root = 0; root < p; ++root) {
    // The root's bytes replace whatever the others held, longer or shorter or none.
    std::vector<char> b = me == root ? payload(root, 0, 1) : std::vector<char>(me * 50 + 7, 'z');
    const std::vector<char> want = payload(root, 0, 1);
    const CommStats before = c.stats();
    c.broadcast(b, root);
    EXPECT_EQ(b, want) << "root " << root;
    const CommStats& after = c.stats();
    EXPECT_EQ(after.collectives - before.collectives, 1);
    const bool sends = me == root && !want.empty();
    EXPECT_EQ(after.messages - before.messages, sends ? p - 1 : 0);
    EXPECT_EQ(after.bytes - before.bytes, sends ? std::int64_t(want.size()) * (p - 1) : 0);
  }
  // An empty broadcast empties every rank's buffer.
  std::vector<char> b(me == 0 ? 0 : 9, 'y');
  c.broadcast(b, 0);
  EXPECT_TRUE(b.empty());
  // A root that is not a rank is refused on every rank alike (before any MPI call).
  EXPECT_THROW(c.broadcast(b, p), std::invalid_argument);
  EXPECT_THROW(c.broadcast(b, -1), std::invalid_argument);
}

TEST(MpiComm, AllgatherDifferentSizes) {
  Comm& c = process_comm();
  const int p = c.size(), me = c.rank();
  // Junk of the wrong count first: resized to p, each filled from its rank.
  std::vector<std::vector<char>> out(p + 2, std::vector<char>(3, 'j'));
  for (int round = 0; round < 3; ++round) {
    const std::vector<char> mine = payload(me, me, round);
    const CommStats before = c.stats();
    c.allgather(mine, out);
    EXPECT_EQ(static_cast<int>(out.size()), p);
    for (int r = 0; r < p && r < static_cast<int>(out.size()); ++r) EXPECT_EQ(out[r], payload(r, r, round)) << "rank " << r << " round " << round;
    const CommStats& after = c.stats();
    EXPECT_EQ(after.collectives - before.collectives, 1);
    EXPECT_EQ(after.messages - before.messages, mine.empty() ? 0 : p - 1);
    EXPECT_EQ(after.bytes - before.bytes, std::int64_t(mine.size()) * (p - 1));
  }
}

TEST(MpiComm, AlltoallEmptyAndNonEmptyBuffersReused) {
  Comm& c = process_comm();
  const int p = c.size(), me = c.rank();
  std::vector<std::vector<char>> send(p), recv;
  std::vector<const char*> data(p, nullptr);
  std::vector<std::size_t> capacity(p, 0);
  for (int round = 0; round < 4; ++round) {
    std::int64_t messages = 0, bytes = 0;
    for (int r = 0; r < p; ++r) {
      send[r] = payload(me, r, round);
      if (r != me && !send[r].empty()) {
        messages += 1;
        bytes += static_cast<std::int64_t>(send[r].size());
      }
    }
    const CommStats before = c.stats();
    c.alltoall(send, recv);
    EXPECT_EQ(static_cast<int>(recv.size()), p);
    for (int r = 0; r < p && r < static_cast<int>(recv.size()); ++r) {
      EXPECT_EQ(recv[r], payload(r, me, round)) << "from rank " << r << " round " << round;
      // A buffer that fits in what it had keeps its memory: no allocation per exchange.
      if (round > 0 && recv[r].size() <= capacity[r]) {
        EXPECT_EQ(recv[r].data(), data[r]) << "from rank " << r;
      }
      capacity[r] = recv[r].capacity();
      data[r] = recv[r].data();
    }
    const CommStats& after = c.stats();
    EXPECT_EQ(after.collectives - before.collectives, 1);
    EXPECT_EQ(after.messages - before.messages, messages);
    EXPECT_EQ(after.bytes - before.bytes, bytes);
    EXPECT_GE(after.seconds, before.seconds);
  }
  // Everything empty: a valid exchange that sends nothing.
  for (auto& s : send) s.clear();
  const CommStats before = c.stats();
  c.alltoall(send, recv);
  for (const auto& r : recv) EXPECT_TRUE(r.empty());
  EXPECT_EQ(c.stats().messages, before.messages);
  // The wrong number of send buffers is refused on every rank alike.
  send.resize(p + 1);
  EXPECT_THROW(c.alltoall(send, recv), std::invalid_argument);
}

TEST(MpiComm, BarrierCounts) {
  Comm& c = process_comm();
  const std::int64_t before = c.stats().collectives;
  c.barrier();
  EXPECT_EQ(c.stats().collectives, before + 1);
}
