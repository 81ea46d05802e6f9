// ThreadSanitizer with an OpenMP runtime that tells it about OpenMP synchronisation (LLVM
// libomp + archer): the DemParallel scene (2548 spheres, box, STL-like facet floor) built
// without the scene reader (which pulls in the PCL/CGAL modules), stepped on 2 threads.
// Built and run by bench/tsan/run_archer.sh (not part of the CMake build).
#include <cstdio>
#include "grains/dem/effects.h"
#include "grains/dem/mesh_wall.h"
#include "grains/dem/world.h"
using namespace grains;
using namespace grains::dem;
int main() {
  World w;
  Material m;
  m.name = "g"; m.kn = 2e4; m.kt = 1.5e4; m.friction = 0.3; m.restitution = 0.5;
  w.materials.materials.push_back(m);
  w.opt.dt = 2e-5;
  const Vec3 lo(0, 0, 0), hi(0.4, 0.4, 0.5);
  w.domain_lo = lo; w.domain_hi = hi;
  Box b;
  for (int k = 0; k < 6; ++k) {
    Wall W; W.name = "w" + std::to_string(k);
    W.normal = Vec3::Zero(); W.normal[k / 2] = k % 2 == 0 ? 1 : -1;
    W.point = k % 2 == 0 ? lo : hi;
    b.wall[k] = static_cast<int>(w.walls().size());
    w.add_wall(W);
  }
  w.box = b;
  Wall M; M.kind = Wall::Kind::Mesh; M.name = "floor";
  M.mesh = std::make_shared<FacetMesh>(FacetMesh::build({{Vec3(0, 0, 0.02), Vec3(0.4, 0, 0.02), Vec3(0.4, 0.4, 0.02)},
                                                          {Vec3(0, 0, 0.02), Vec3(0.4, 0.4, 0.02), Vec3(0, 0.4, 0.02)}}));
  w.add_wall(M);
  const std::uint32_t s = w.add_shape(PolySuperellipsoid::sphere(0.0145));
  const double d = 0.4 / 14;
  for (int i = 0; i < 14; ++i)
    for (int j = 0; j < 14; ++j)
      for (int k = 0; k < 13; ++k)
        w.add_particle(s, 0, Vec3((i + 0.5) * d, (j + 0.5) * d, 0.02 + (k + 0.5) * d), Quat::Identity());
  w.initialise();
  Gravity g(Gravity::Options{});
  std::vector<Effect*> fx{&g};
  PhaseLists lists;
  lists.build(fx);
  w.compute_forces(lists);
  for (int step = 0; step < 20; ++step) w.step(lists);
  std::printf("steps %lld, touching %lld, floor contacts %d, x0 %.17g\n", (long long)w.step_count,
              (long long)w.stats.touching_pairs, w.walls().back().contacts, w.particles().x[0].z());
}
