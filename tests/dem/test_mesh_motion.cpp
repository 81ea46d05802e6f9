// Turning mesh walls (walls.h: angular_velocity about centre, with velocity): the facets
// follow the analytic rigid motion, the contact law sees the wall's velocity at the contact
// point, the facet grid (in mesh coordinates) misses no contact of a turning drum, grains in
// a rotating closed drum are carried up its wall in the drum's sense, and a run with a
// turning mesh resumes from a checkpoint bit-identically (its outputs: tests/demio).
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "grains/contact/contact.h"
#include "grains/checkpoint/checkpoint.h"
#include "grains/dem/mesh_wall.h"
#include "grains/scene/scene.h"
#include "support/dem_scratch.h"
#include "support/drum.h"

namespace fs = std::filesystem;
using namespace grains::dem;
using grains::Vec3;
using Tri = std::array<Vec3, 3>;

namespace {

using grains::testdem::closed_drum;
using grains::testdem::drum_scene;
using grains::testdem::kMaterials;
using grains::testdem::scratch_dir;

// Angular momentum of the grains about the drum's axis (x through the origin).
double axial_momentum(const World& w) {
  double L = 0;
  for (std::size_t k = 0; k < w.particles().size(); ++k) {
    const Vec3& x = w.particles().x[k];
    L += w.particles().mass[k] * (x.y() * w.particles().v[k].z() - x.z() * w.particles().v[k].y());
    L += (w.particles().q[k].toRotationMatrix() * w.particles().inertia[k].asDiagonal() * w.particles().q[k].toRotationMatrix().transpose() * w.particles().omega[k]).x();
  }
  return L;
}

}  // namespace

TEST(DemMeshMotion, FacetsFollowTheAnalyticRigidMotion) {
  const fs::path d = scratch_dir("mesh_motion_analytic");
  write_stl((d / "drum.stl").string(), closed_drum(0.1, 0.1, 16));
  // A general axis, a pivot off the box centre and a translation; one grain far away.
  const Vec3 w(0.7, 0.2, -0.4), v(0.01, -0.02, 0.005), c0(0.3, 0.05, -0.1), t0(0.2, 0, 0);
  std::ostringstream o;
  o.precision(17);
  o << "[domain]\nmin = [-1, -1, -1]\nmax = [1, 1, 1]\n[time]\ndt = 1e-4\n" << kMaterials
    << "[[walls]]\ntype = \"mesh\"\nfile = \"drum.stl\"\ntranslate = [" << t0.x() << ", " << t0.y() << ", " << t0.z()
    << "]\nvelocity = [" << v.x() << ", " << v.y() << ", " << v.z() << "]\nangular_velocity = [" << w.x() << ", " << w.y()
    << ", " << w.z() << "]\ncentre = [" << c0.x() << ", " << c0.y() << ", " << c0.z() << "]\n"
    << "[[particles]]\ncount = 1\nregion = { min = [0.8, 0.8, 0.8], max = [0.9, 0.9, 0.9] }\n"
       "shape = { kind = \"sphere\", radius = 0.02 }\n[[stages]]\nstop = { steps = 20000 }\n";
  Scene sc = load_scene_text(o.str(), "motion.toml", d.string());
  const World& before = sc.sim.world;
  const Wall W0 = before.wall(0);
  std::vector<Vec3> start;
  for (const Vec3& m : W0.mesh->v) start.push_back(W0.to_world(m));
  sc.sim.run();
  const World& after = sc.sim.world;
  const Wall& W = after.wall(0);
  const double t = 20000 * 1e-4;
  const Eigen::AngleAxisd rot(w.norm() * t, w.normalized());
  double worst = 0, size = 0;
  for (std::size_t i = 0; i < start.size(); ++i) {
    const Vec3 expect = c0 + v * t + rot * (start[i] - c0);
    worst = std::max(worst, (W.to_world(W.mesh->v[i]) - expect).norm());
    size = std::max(size, (start[i] - c0).norm());
  }
  std::cout << "after " << w.norm() * t << " rad: worst vertex error " << worst << " m of " << size << " m\n";
  EXPECT_GT(w.norm() * t, 1.5);  // a large turn, not a small-angle check
  EXPECT_LT(worst, 1e-12 * size) << "worst " << worst << " of " << size;
  // The wall's velocity at a facet corner is the rigid motion's.
  const Vec3 x = W.to_world(W.mesh->v[0]);
  EXPECT_LT((W.velocity_at(x) - (v + w.cross(x - (c0 + v * t)))).norm(), 1e-12);
  EXPECT_EQ(after.stats.wall_contacts, 0);
}

TEST(DemMeshMotion, FrictionSeesTheWallVelocityAtTheContactPoint) {
  // A sphere at rest on a flat facet pair spinning about z through the origin: at (0.3, 0)
  // the facets move along +y at 0.3 w, so friction pulls the sphere along +y. (With the
  // wall's translation velocity only, zero here, there would be no tangential force.)
  const fs::path d = scratch_dir("mesh_motion_friction");
  const double h = 1;
  write_stl((d / "sq.stl").string(), {{Vec3(-h, -h, 0), Vec3(h, -h, 0), Vec3(h, h, 0)}, {Vec3(-h, -h, 0), Vec3(h, h, 0), Vec3(-h, h, 0)}});
  const double R = 0.05, depth = 0.002, wz = 2, rho = 0.3, dt = 1e-5;
  std::ostringstream o;
  o.precision(17);
  o << "[domain]\nmin = [-1, -1, -1]\nmax = [1, 1, 1]\n[time]\ndt = " << dt << "\n" << kMaterials
    << "[[walls]]\ntype = \"mesh\"\nfile = \"sq.stl\"\nangular_velocity = [0, 0, " << wz << "]\ncentre = [0, 0, 0]\n"
    << "[[particles]]\ncount = 1\nplacement = \"lattice\"\nlattice = [1, 1, 1]\n"
       "region = { min = [0.29, -0.01, 0.1], max = [0.31, 0.01, 0.12] }\nshape = { kind = \"sphere\", radius = 0.05 }\n"
       "[[stages]]\nstop = { steps = 1 }\n";
  Scene sc = load_scene_text(o.str(), "spin.toml", d.string());
  World& w = sc.sim.world;
  w.particles().x[0] = Vec3(rho, 0, R - depth);
  w.initialise();
  sc.sim.run();  // the first force evaluation, then one step
  ASSERT_EQ(w.stats.wall_contacts, 1);
  // One step of the incremental spring (two force evaluations: at t = 0 the spring starts
  // from zero and takes kt vrel dt at each): about 2 kt (rho w) dt along +y, far below
  // the Coulomb cap.
  const double expect = 2 * 1.5e4 * rho * wz * dt;
  const Vec3 F = w.mesh_contacts().cur[0].force;
  std::cout << "friction force " << F.transpose() << " N, expected about " << expect << " N along +y\n";
  EXPECT_GT(F.y(), 0.5 * expect) << F.transpose();
  EXPECT_LT(F.y(), 1.5 * expect) << F.transpose();
  EXPECT_LT(std::abs(F.x()), 0.05 * F.y()) << F.transpose();
}

TEST(DemMeshMotion, GridMissesNoContactOfATurningDrum) {
  // Every facet a brute-force search over all facets finds touching a grain must be among
  // the grid's candidates for that grain (the lookup in mesh coordinates), at many poses.
  const fs::path d = scratch_dir("mesh_motion_grid");
  write_stl((d / "drum.stl").string(), closed_drum(0.1, 0.1, 24));
  Scene sc = load_scene_text(drum_scene(6.0, 6000), "drum.toml", d.string());
  struct Check : Observer {
    std::int64_t touching = 0, missed = 0, checks = 0;
    void stepped(const World& w, const Stage&, int, std::int64_t k) override {
      if (k % 100 != 0) return;
      ++checks;
      const Wall& W = w.wall(0);
      const FacetMesh& M = *W.mesh;
      for (std::size_t i = 0; i < w.particles().size(); ++i) {
        const double R = w.particles().radius[i];
        std::set<std::uint32_t> cand;
        const Vec3 c = W.to_mesh(w.particles().x[i]);
        M.for_each_candidate(c - Vec3::Constant(R), c + Vec3::Constant(R), [&](std::uint32_t t) { cand.insert(t); });
        for (std::uint32_t t = 0; t < M.tri.size(); ++t) {
          const auto& f = M.tri[t];
          const grains::contact::Result r = grains::contact::collide_triangle(
              w.posed(i), W.to_world(M.v[f[0]]), W.to_world(M.v[f[1]]), W.to_world(M.v[f[2]]), w.opt.detector, nullptr,
              &w.shape_of(i).bound);
          if (!r.touching || !(r.depth > 0)) continue;
          ++touching;
          missed += cand.count(t) == 0;
        }
      }
    }
  } check;
  sc.sim.run(&check);
  std::cout << check.checks << " poses: " << check.touching << " touching (grain, facet) pairs by brute force, " << check.missed
            << " not among the grid's candidates\n";
  EXPECT_EQ(check.checks, 60);
  EXPECT_GT(check.touching, 200);  // the grains lie on the turning wall most of the time
  EXPECT_EQ(check.missed, 0) << "of " << check.touching;
}

TEST(DemMeshMotion, RotatingDrumCarriesGrainsUpItsWall) {
  // 14 grains fall onto the bottom of a drum turning at +-4 rad/s; friction at the wall,
  // moving at w x (x - axis), drags the bed up the side in the drum's sense (the bed then
  // slumps back now and then: at this fill the drum slumps rather than rolls).
  const fs::path d = scratch_dir("mesh_motion_drum");
  const double r = 0.1, L = 0.1;
  const int n = 24;
  write_stl((d / "drum.stl").string(), closed_drum(r, L, n));
  for (double wx : {4.0, -4.0}) {
    Scene sc = load_scene_text(drum_scene(wx, 4000), "drum.toml", d.string());
    struct Trace : Observer {
      std::vector<double> L;  // every 100 steps
      void stepped(const World& w, const Stage&, int, std::int64_t k) override {
        if (k % 100 == 0) L.push_back(axial_momentum(w));
      }
    } trace;
    sc.sim.run(&trace);
    const World& w = sc.sim.world;
    ASSERT_EQ(w.particles().size(), 14u);
    double mean_y = 0;
    for (std::size_t k = 0; k < w.particles().size(); ++k) {
      ASSERT_TRUE(w.particles().x[k].allFinite() && w.particles().v[k].allFinite() && w.particles().omega[k].allFinite()) << k;
      EXPECT_LT(std::hypot(w.particles().x[k].y(), w.particles().x[k].z()), r * std::cos(M_PI / n)) << k;  // inside the n-gon
      EXPECT_LT(std::abs(w.particles().x[k].x()), L / 2) << k;
      mean_y += w.particles().x[k].y() / w.particles().size();
    }
    const double s = wx > 0 ? 1 : -1;
    ASSERT_EQ(trace.L.size(), 40u);
    // Landed by step 1000 (0.1 s); from then on the grains' angular momentum about the axis
    // has the drum's sense and grows while the bed is carried up (to step 3000).
    for (int k = 9; k < 30; ++k) EXPECT_GT(s * trace.L[k], 0) << wx << " step " << 100 * (k + 1);
    EXPECT_GT(s * trace.L[24], 1.5 * s * trace.L[9]) << wx;
    // The wall at the bottom moves along w x (0, 0, -r): +y for wx > 0; the bed went that way.
    std::cout << "wx " << wx << ": L(1000) " << trace.L[9] << ", L(2500) " << trace.L[24] << " kg m^2/s, mean y " << mean_y
              << " m\n";
    EXPECT_GT(s * mean_y, 0.03) << wx;
    // The lifted bed's weight acts on the +y side (for wx > 0): its torque on the drum about
    // the axis resists the rotation; series.csv reports it for a turning mesh.
    EXPECT_LT(s * w.mesh_torque(0).x(), 0) << wx << " " << w.mesh_torque(0).transpose();
    EXPECT_EQ(w.mesh_contacts().dropped, 0);
    EXPECT_GT(w.wall(0).contacts, 5);
  }
}

TEST(DemMeshMotion, TurningMeshCheckpointResumesBitIdentically) {
  const fs::path d = scratch_dir("mesh_motion_ckpt");
  write_stl((d / "drum.stl").string(), closed_drum(0.1, 0.1, 24));
  const std::string text = drum_scene(5.0, 3000);
  Scene straight = load_scene_text(text, "drum.toml", d.string());
  straight.sim.run();
  Scene first = load_scene_text(text, "drum.toml", d.string());
  // stopped while the grains lie on the turning wall
  grains::testdem::StopAt stop(first.sim, 2100);
  first.sim.run(&stop);
  ASSERT_GT(first.sim.world.wall(0).contacts, 0);
  ASSERT_NE(first.sim.world.wall(0).orientation.coeffs(), grains::Quat::Identity().coeffs());
  save_checkpoint((d / "c.bin").string(), first.sim, first.hash);
  Scene second = load_scene_text(text, "drum.toml", d.string());
  load_checkpoint((d / "c.bin").string(), second.sim, second.hash);
  EXPECT_EQ(second.sim.world.wall(0).orientation.coeffs(), first.sim.world.wall(0).orientation.coeffs());
  second.sim.run();
  const World &a = straight.sim.world, &b = second.sim.world;
  EXPECT_EQ(a.wall(0).orientation.coeffs(), b.wall(0).orientation.coeffs());
  EXPECT_EQ(a.wall(0).rot, b.wall(0).rot);
  grains::testdem::expect_same_state(a, b);
}

TEST(DemMeshWall, InsidePlacesCentresInAClosedMeshOnly) {
  const fs::path d = scratch_dir("mesh_inside");
  const double r = 0.1, L = 0.1;
  const int n = 24;
  write_stl((d / "drum.stl").string(), closed_drum(r, L, n));
  {
    FacetMesh m = FacetMesh::build(closed_drum(r, L, n));
    EXPECT_EQ(m.open_edges(), 0u);
    // On the axis, at vertex heights and in the caps' planes' neighbourhood: rays through
    // edges and vertices are outvoted.
    for (const Vec3& x : {Vec3(0, 0, 0), Vec3(0.049, 0, 0), Vec3(0, 0.09, 0), Vec3(0.01, 0, -0.0999 * std::cos(M_PI / n))})
      EXPECT_TRUE(m.contains(x)) << x.transpose();
    for (const Vec3& x : {Vec3(0.051, 0, 0), Vec3(0, 0.11, 0), Vec3(0, 0.1, 0.1), Vec3(-0.2, 0, 0)})
      EXPECT_FALSE(m.contains(x)) << x.transpose();
  }
  // The drum's bounding box as the region: its corners lie outside the drum, far enough
  // from it for small grains not to touch it.
  auto scene = [&](const std::string& inside) {
    return std::string("[domain]\nmin = [-0.2, -0.2, -0.2]\nmax = [0.2, 0.2, 0.2]\n") + kMaterials +
           "[[walls]]\ntype = \"mesh\"\nname = \"drum\"\nfile = \"drum.stl\"\n"
           "[[particles]]\ncount = 100\nregion = { min = [-0.05, -0.1, -0.1], max = [0.05, 0.1, 0.1] }\n" + inside +
           "shape = { kind = \"sphere\", radius = 0.008 }\n[[stages]]\nstop = { steps = 1 }\n";
  };
  auto out_of_drum = [&](const World& w) {
    int out = 0;
    for (std::size_t k = 0; k < w.particles().size(); ++k) out += std::hypot(w.particles().x[k].y(), w.particles().x[k].z()) > r * std::cos(M_PI / n);
    return out;
  };
  // Without `inside` (facet contact rejected only) some grains start outside the drum.
  EXPECT_GT(out_of_drum(load_scene_text(scene(""), "drum.toml", d.string()).sim.world), 2);
  Scene sc = load_scene_text(scene("inside = \"drum\"\n"), "drum.toml", d.string());
  World& w = sc.sim.world;
  ASSERT_EQ(w.particles().size(), 100u);
  EXPECT_EQ(out_of_drum(w), 0);
  w.compute_forces(PhaseLists{});
  EXPECT_EQ(w.stats.wall_contacts, 0);
  {
    // A lattice over the bounding box: the sites outside the drum (its corners) are skipped.
    std::string lat = scene("inside = \"drum\"\nplacement = \"lattice\"\nlattice = [2, 7, 7]\n");
    lat.replace(lat.find("count = 100"), 11, "count = 60");
    Scene sl = load_scene_text(lat, "drum.toml", d.string());
    ASSERT_EQ(sl.sim.world.particles().size(), 60u);
    EXPECT_EQ(out_of_drum(sl.sim.world), 0);
  }
  // Errors: no such wall, and a mesh that is not closed.
  auto error_of = [&](const std::string& text) -> std::string {
    try {
      load_scene_text(text, "scene.toml", d.string());
    } catch (const SceneError& e) {
      return e.what();
    }
    return "";
  };
  const std::string e1 = error_of(scene("inside = \"drum2\"\n"));
  EXPECT_NE(e1.find("scene.toml:18"), std::string::npos) << e1;
  EXPECT_NE(e1.find("particles[0].inside"), std::string::npos) << e1;
  EXPECT_NE(e1.find("no mesh wall named 'drum2'"), std::string::npos) << e1;
  auto open = closed_drum(r, L, n);
  open.pop_back();
  write_stl((d / "drum.stl").string(), open);
  const std::string e2 = error_of(scene("inside = \"drum\"\n"));
  EXPECT_NE(e2.find("particles[0].inside"), std::string::npos) << e2;
  EXPECT_NE(e2.find("not closed (3 facet edges"), std::string::npos) << e2;
}

TEST(DemMeshMotion, VersionThreeCheckpointLoadsWithTheIdentityPose) {
  // A version-3 file is a current one without the per-wall pose record (angular velocity,
  // centre, orientation: 10 doubles after each wall's contact count); no mesh turned then.
  const fs::path d = scratch_dir("mesh_motion_v3");
  write_stl((d / "drum.stl").string(), closed_drum(0.1, 0.1, 24));
  std::string text = drum_scene(0.0, 2000);
  text.insert(text.find("file = \"drum.stl\"\n") + 18, "translate = [0.000123, -0.000456, 0.000789]\n");
  // The runs of version-3 days solved every contact every step (carry_steps 1, the default
  // until version 9): run so, with the scene text leaving it to the default.
  Scene straight = load_scene_text(text, "drum.toml", d.string());
  straight.sim.world.opt.carry_steps = 1;
  straight.sim.run();
  Scene first = load_scene_text(text, "drum.toml", d.string());
  first.sim.world.opt.carry_steps = 1;
  grains::testdem::StopAt stop(first.sim, 1200);
  first.sim.run(&stop);
  ASSERT_GT(first.sim.world.wall(0).contacts, 0);
  save_checkpoint((d / "c4.bin").string(), first.sim, first.hash);
  std::string bytes;
  {
    std::ifstream is(d / "c4.bin", std::ios::binary);
    std::ostringstream ss;
    ss << is.rdbuf();
    bytes = ss.str();
  }
  // Version 10 added the checksum after the trailer: cut it.
  bytes.resize(bytes.size() - 8);
  // Version 9 added the numerical options' record (a string, "skin=..." first) after the
  // stage position: cut it.
  {
    const std::size_t r = bytes.find("skin=");
    ASSERT_NE(r, std::string::npos);
    std::uint64_t len = 0;
    std::memcpy(&len, bytes.data() + r - 8, 8);
    ASSERT_LT(len, 4096u);
    bytes.erase(r - 8, 8 + len);
  }
  const Wall& W = first.sim.world.wall(0);
  std::string key(48, '\0');
  std::memcpy(key.data(), W.point.data(), 24);
  std::memcpy(key.data() + 24, W.normal.data(), 24);
  const std::size_t at = bytes.find(key);
  ASSERT_NE(at, std::string::npos);
  ASSERT_EQ(bytes.find(key, at + 1), std::string::npos);  // the wall record, once
  const std::size_t record = 4 * 24 + 8 + 4;              // point, normal, velocity, force, stiffness, contacts
  bytes.erase(at + record, 80);
  // Version 5 added the pairs' proven gaps after the facet contact slots, version 6 the
  // pairs' support caches after them, just before the neighbour list's build positions (one
  // per particle): cut both.
  {
    const World whole = first.sim.world.gathered();  // as the checkpoint holds it: in id order
    const auto& gap = whole.pairs().gap;
    const auto& cache = whole.pairs().cache;
    const std::uint64_t n = gap.size(), nc = cache.size(), np = first.sim.world.particles().size();
    const std::size_t cache_bytes = sizeof(grains::contact::SupportCache) * nc;
    std::string block(8 + 8 * n + 8 + cache_bytes + 8, '\0');
    std::memcpy(block.data(), &n, 8);
    if (n) std::memcpy(block.data() + 8, gap.data(), 8 * n);
    std::memcpy(block.data() + 8 + 8 * n, &nc, 8);
    if (nc) std::memcpy(block.data() + 16 + 8 * n, cache.data(), cache_bytes);
    std::memcpy(block.data() + 16 + 8 * n + cache_bytes, &np, 8);
    const std::size_t g = bytes.find(block, at);
    ASSERT_NE(g, std::string::npos);
    ASSERT_EQ(bytes.find(block, g + 1), std::string::npos);
    bytes.erase(g, 16 + 8 * n + cache_bytes);
  }
  // Version 6 also added two reuse counters to the step statistics (the fifth and the last
  // of twelve 64-bit fields): write them in the version-5 layout.
  {
    const StepStats& st = first.sim.world.stats;
    static_assert(sizeof(StepStats) == 12 * 8);
    std::string now(sizeof st, '\0');
    std::memcpy(now.data(), &st, sizeof st);
    const std::size_t k = bytes.find(now, at);
    ASSERT_NE(k, std::string::npos);
    std::string v5 = now.substr(0, 4 * 8) + now.substr(5 * 8, 6 * 8);
    bytes.replace(k, sizeof st, v5);
    // Version 7 added the plane walls' support caches right after the statistics: cut them.
    const std::uint64_t nc = first.sim.world.plane_contacts().cache.size();
    std::uint64_t stored = ~0ull;
    std::memcpy(&stored, bytes.data() + k + v5.size(), 8);
    ASSERT_EQ(stored, nc);
    bytes.erase(k + v5.size(), 8 + sizeof(grains::contact::PlaneCache) * nc);
    // Version 8 added the pairs' carried contacts right after those (carry off here: an
    // empty array): cut it.
    ASSERT_TRUE(first.sim.world.pairs().carry.empty());
    ASSERT_EQ(bytes.compare(k + v5.size(), 8, std::string(8, '\0')), 0);
    bytes.erase(k + v5.size(), 8);
  }
  const std::uint32_t v3 = 3;
  std::memcpy(bytes.data() + 8, &v3, 4);
  std::ofstream(d / "c3.bin", std::ios::binary) << bytes;
  Scene second = load_scene_text(text, "drum.toml", d.string());
  ASSERT_EQ(second.sim.world.opt.carry_steps, 8);  // this build's default ...
  std::vector<std::string> notes;
  load_checkpoint((d / "c3.bin").string(), second.sim, second.hash, nullptr, &notes);
  EXPECT_EQ(second.sim.world.wall(0).orientation.coeffs(), grains::Quat::Identity().coeffs());
  // ... gives way to the run's: a file before version 9 ran with carry_steps 1.
  EXPECT_EQ(second.sim.world.opt.carry_steps, 1);
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_NE(notes[0].find("carry_steps = 1"), std::string::npos) << notes[0];
  second.sim.run();
  grains::testdem::expect_same_state(straight.sim.world, second.sim.world);
  // A newer version than this build knows is refused with its number.
  const std::uint32_t v6 = kCheckpointVersion + 1;
  std::memcpy(bytes.data() + 8, &v6, 4);
  std::ofstream(d / "c6.bin", std::ios::binary) << bytes;
  Scene third = load_scene_text(text, "drum.toml", d.string());
  try {
    load_checkpoint((d / "c6.bin").string(), third.sim, third.hash);
    ADD_FAILURE() << "version " << v6 << " loaded";
  } catch (const CheckpointError& e) {
    const std::string want = "version " + std::to_string(v6) + ", this build reads 1 to " + std::to_string(kCheckpointVersion);
    EXPECT_NE(std::string(e.what()).find(want), std::string::npos) << e.what();
  }
}

TEST(DemMeshMotion, ShippedDrumSceneStartsInsideAndTumbles) {
  // data/scenes/drum_stl.toml with fewer grains for 0.5 s (the full run is ~40 s).
  const std::string path = std::string(GRAINS_SOURCE_DIR) + "/data/scenes/drum_stl.toml";
  Scene sc = load_scene(path, {"particles[0].count=40", "particles[1].count=20", "stages[0].stop.time=0.5"});
  World& w = sc.sim.world;
  ASSERT_EQ(w.particles().size(), 60u);
  const double R = 0.15 * std::cos(M_PI / 48), L = 0.08;
  auto inside = [&](std::size_t k) {
    return std::hypot(w.particles().x[k].y(), w.particles().x[k].z()) < R && std::abs(w.particles().x[k].x()) < L / 2 && w.particles().x[k].allFinite();
  };
  for (std::size_t k = 0; k < w.particles().size(); ++k) EXPECT_TRUE(inside(k)) << k;
  w.compute_forces(PhaseLists{});
  EXPECT_EQ(w.stats.wall_contacts, 0);  // no grain starts on the facets
  sc.sim.run();
  double mean_y = 0;
  for (std::size_t k = 0; k < w.particles().size(); ++k) {
    EXPECT_TRUE(inside(k)) << k;
    mean_y += w.particles().x[k].y() / w.particles().size();
  }
  EXPECT_GT(mean_y, 0.01);  // carried up the +y side (w = +3 rad/s about x)
  EXPECT_GT(w.wall(0).contacts, 10);
  EXPECT_EQ(w.mesh_contacts().dropped, 0);
}

TEST(DemMeshMotion, RollingResistanceIsRelativeToTheTurningWall) {
  // A sphere on the axis of a facet pair spinning about z, spinning with it: it does not
  // roll on the wall, so no rolling torque (against its absolute spin there would be
  // mu_r R Fn); spinning the other way it gets the full torque against the relative spin.
  const fs::path d = scratch_dir("mesh_motion_rolling");
  write_stl((d / "sq.stl").string(), {{Vec3(-1, -1, 0), Vec3(1, -1, 0), Vec3(1, 1, 0)}, {Vec3(-1, -1, 0), Vec3(1, 1, 0), Vec3(-1, 1, 0)}});
  const double R = 0.05, depth = 0.002, wz = 2;
  for (const double spin : {wz, -wz}) {
    std::ostringstream o;
    o << "[domain]\nmin = [-1, -1, -1]\nmax = [1, 1, 1]\n[time]\ndt = 1e-5\n" << kMaterials
      << "[[walls]]\ntype = \"mesh\"\nfile = \"sq.stl\"\nangular_velocity = [0, 0, " << wz << "]\ncentre = [0, 0, 0]\n"
      << "[[particles]]\ncount = 1\nplacement = \"lattice\"\nlattice = [1, 1, 1]\n"
         "region = { min = [-0.01, -0.01, 0.1], max = [0.01, 0.01, 0.12] }\nshape = { kind = \"sphere\", radius = 0.05 }\n"
         "[[stages]]\nstop = { steps = 1 }\n";
    Scene sc = load_scene_text(o.str(), "roll.toml", d.string());
    World& w = sc.sim.world;
    w.particles().x[0] = Vec3(0, 0, R - depth);
    w.initialise();
    w.particles().omega[0] = Vec3(0, 0, spin);
    w.compute_forces(PhaseLists{});
    ASSERT_EQ(w.stats.wall_contacts, 1);
    const double full = 0.1 * R * 2e4 * depth;  // mu_r R Fn
    if (spin == wz) EXPECT_LT(w.particles().t[0].norm(), 1e-12 * full) << w.particles().t[0].transpose();
    else EXPECT_NEAR(w.particles().t[0].z(), full, 1e-3 * full) << w.particles().t[0].transpose();
  }
}
