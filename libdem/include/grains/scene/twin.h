// The digital twin of a CT specimen: every grain of a library from `grains ct` placed at its
// recorded pose (docs/ct.md "The digital twin", scene key `placement = "poses"` in
// docs/scene.md). The scene reader calls these with plain values; relaxing the overlaps that
// fitting leaves is the engine's relax_overlaps effect (grains/dem/relax.h).
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "grains/library/library.h"
#include "grains/shape/posed_shape.h"

namespace grains::dem {

class World;

// One grain at its pose: the shape's geometric centre and its rotation shape -> specimen.
struct TwinGrain {
  PolySuperellipsoid shape = PolySuperellipsoid::sphere(1.0);
  Vec3 centre = Vec3::Zero();
  Quat orientation = Quat::Identity();
  std::int64_t label = -1;
};

// The grains of `lib` (read from `file`, named in messages) at their poses, every length
// (shapes and positions, about the specimen's origin) multiplied by `scale`. A library can be
// placed so only if its poses share one frame: every particle must carry its CT `label` (a
// library from `grains ct`, or ct-synth's truth) and all must come from one `source`; anything
// else (a fitted library, whose poses are in each scan's own frame; a generated one, all at
// the origin) throws std::invalid_argument naming the file, the particle and the key.
std::vector<TwinGrain> twin_grains(const library::Library& lib, const std::string& file, double scale = 1);

// The exact axis-aligned extent of the posed grains (support points along +-x, +-y, +-z).
std::pair<Vec3, Vec3> twin_extent(const std::vector<TwinGrain>& grains);

// Adds the grains to `w` at their poses (mass centres and principal axes from the shapes'
// closed forms), at rest, with material `material`; shapes at scale `initial_scale` about their
// mass centres. Returns the index of the first particle added.
std::size_t place_twin(World& w, const std::vector<TwinGrain>& grains, std::uint32_t material, double initial_scale = 1);

// A block of grains placed by place_twin: its first particle, its grains, its library file.
struct TwinBlock {
  std::size_t first = 0;
  const std::vector<TwinGrain>* grains = nullptr;
  std::string library;
};
// What `grains run` says of a twin when the scene is read: "SCENE: N grains placed at their
// poses from LIB; largest initial overlap 0.0102 d_eq (depth 1.5e-05, particle 1 (label 2)
// and particle 5 (label 6))". Computes the initialised world's contacts for it
// (World::compute_forces without effects: the run computes them again).
std::string twin_note(World& w, const std::string& scene, const std::vector<TwinBlock>& blocks);

}  // namespace grains::dem
