// Putting grains into a World at the start of a run: on a lattice or at random without
// overlap (rejection sampling against the grains placed so far), kept off the mesh walls'
// facets and, if asked, with their centres inside a closed mesh wall. The options are
// plain values and the shapes are drawn by the caller (the scene reader draws them from the
// library module's distributions), so that other placements (a scanned packing at its
// recorded poses) sit beside this one.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "grains/dem/world.h"

namespace grains::dem {

struct PlacementOptions {
  enum class Layout { Lattice, Random };
  Layout layout = Layout::Random;
  bool random_orientation = true;  // false: the shapes' axes along the world's
  Vec3 lo = Vec3::Zero(), hi = Vec3::Zero();  // the region the centres are placed in
  std::array<long, 3> lattice{0, 0, 0};       // sites per axis (Lattice), filled x fastest
  std::uint32_t material = 0;
  Vec3 velocity = Vec3::Zero();
  bool overlap = false;           // grains may start overlapping each other and mesh facets
  std::string inside;             // a closed mesh wall holding the centres ("": none)
  std::int64_t attempts = 2000;   // random positions tried per grain (Random)
  double initial_scale = 1;       // the shapes' scale when placed
};

// A placement that cannot be made; option() is the option at fault ("lattice", "region",
// "placement" or "inside"), what() says why in the terms of the options.
class PlacementError : public std::runtime_error {
 public:
  PlacementError(std::string option, const std::string& what) : std::runtime_error(what), option_(std::move(option)) {}
  const std::string& option() const { return option_; }

 private:
  std::string option_;
};

// Places blocks of grains one after another; the grains placed at random by earlier
// blocks are remembered, so that a later block does not overlap them.
class Placer {
 public:
  // Adds `shapes` to w's shape table and one grain per shape to w's particles (random
  // layout: largest bounding radius first, the hardest to fit going in while there is
  // room). Positions and random orientations are drawn from `rng`. Throws PlacementError.
  void place(World& w, const std::vector<PolySuperellipsoid>& shapes, const PlacementOptions& o, std::mt19937_64& rng);

 private:
  // Uniform hash grid of the placed grains' bounding balls.
  double cell_ = 1;
  Vec3 lo_ = Vec3::Zero();
  std::map<std::array<long, 3>, std::vector<std::pair<Vec3, double>>> cells_;
  std::array<long, 3> key(const Vec3& x) const;
  bool free(const Vec3& x, double r) const;
};

}  // namespace grains::dem
