// The domain decomposition of a world over the ranks of a Comm (World::distribute).
//
// Each rank owns the grains whose centres lie in its box, a cell of a recursive coordinate
// bisection of the grains weighted by their contacts' cost; it holds, after its own grains,
// ghosts: copies of the other ranks' grains that can touch its own before the next
// neighbour rebuild. Between rebuilds the ghost lists are fixed and each step sends the
// ghosts' new positions and velocities (after the drift); at a rebuild grains whose centres
// left the box migrate with their contact state to the rank now owning them, the ghosts are
// chosen again, and the neighbour list is rebuilt with the pairs' state carried by the
// grains' ids. A pair with grains on two ranks is computed on both, from the same inputs in
// the same roles, so both get the same bits; its forces go to each rank's own grain only
// (no reverse exchange). With the sums of World (contacts by id, exact wall and measurement
// sums) a run gives the same results on any number of ranks.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "grains/dem/comm.h"
#include "grains/dem/world.h"

namespace grains::dem {

struct Decomposition {
  explicit Decomposition(Comm& c) : comm(c) {}

  Comm& comm;
  // The partition: a bisection tree over the ranks (leaf: rank >= 0) and each rank's box
  // (outer faces at +-infinity).
  struct Node {
    int axis = 0;
    double cut = 0;
    int left = -1, right = -1;
    int rank = -1;
  };
  std::vector<Node> tree;
  std::vector<Vec3> box_lo, box_hi;
  // Ghost exchange: the rows this rank sends to each rank (its own grains, in the order the
  // receiver stores them), and where each rank's ghosts sit here.
  std::vector<std::vector<std::uint32_t>> send_rows;
  std::vector<std::size_t> ghost_begin;  // size ranks + 1: rank r's ghosts are [begin[r], begin[r+1])
  std::vector<std::vector<char>> out, in;  // message buffers, kept between steps
  int rebuilds_since_balance = 0;
  // Rebalance when the most loaded rank's modelled cost exceeds the mean by this factor, and
  // at most every this many rebuilds.
  static constexpr double kImbalance = 1.05;
  static constexpr int kBalanceEvery = 10;
  // Counters for the run's summary.
  std::int64_t migrated = 0, ghost_rows_sent = 0, balances = 0;
  std::array<std::int64_t, 6> crossed{};  // migrations out through each face (x-, x+, ...)
  double seconds = 0;  // in this rank's exchanges (waiting included)

  int rank() const { return comm.rank(); }
  int ranks() const { return comm.size(); }
  int owner(const Vec3& x) const;
  // Partition of grains at x with costs `cost` (the same list on every rank, in id order).
  void partition(const std::vector<Vec3>& x, const std::vector<double>& cost, const std::vector<std::int64_t>& id);
  double box_distance2(int r, const Vec3& x) const;

  // From a whole world held alike by every rank (after initialise or a checkpoint): keep
  // this rank's grains and, as ghosts, every partner of theirs in the neighbour list.
  void distribute(World& w);
  // After the drift: the ghosts' new state from their owners.
  void exchange_ghosts(World& w);
  // The neighbour rebuild: rebalance when due, migrate, choose the ghosts, rebuild the pairs.
  void rebuild(World& w);
  // Every rank's own grains, in id order, on rank 0 (empty elsewhere). Collective.
  World gather(const World& w) const;
};

}  // namespace grains::dem
