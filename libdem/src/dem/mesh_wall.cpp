// Facet walls (see grains/dem/mesh_wall.h): STL reading, the welded mesh with its adjacency
// and facet grid, and the world's mesh-contact phase.
#include "grains/dem/mesh_wall.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>

#include "dem/wall_law.h"
#include "grains/contact/contact.h"
#include "grains/contact/gjk.h"
#include "grains/dem/world.h"
#include "grains/shape/output_file.h"

namespace grains::dem {

namespace {

bool finite(const Vec3& v) { return v.allFinite(); }

std::vector<std::array<Vec3, 3>> read_ascii(const std::string& path, const std::string& text) {
  std::istringstream is(text);
  std::vector<std::array<Vec3, 3>> out;
  std::string word;
  std::array<Vec3, 3> t;
  int corner = 0;
  while (is >> word) {
    if (word == "vertex") {
      double x, y, z;
      if (!(is >> x >> y >> z))
        throw StlError(path + ": ASCII STL: a vertex without three numbers (facet " + std::to_string(out.size() + 1) + ")");
      if (corner >= 3) throw StlError(path + ": ASCII STL: a facet with more than three vertices");
      t[corner++] = Vec3(x, y, z);
    } else if (word == "endloop") {
      if (corner != 3)
        throw StlError(path + ": ASCII STL: facet " + std::to_string(out.size() + 1) + " has " + std::to_string(corner) +
                       " vertices, not 3");
      for (const Vec3& c : t)
        if (!finite(c)) throw StlError(path + ": non-finite vertex in facet " + std::to_string(out.size() + 1));
      out.push_back(t);
      corner = 0;
    }
  }
  if (corner != 0) throw StlError(path + ": ASCII STL: truncated (a facet without its endloop)");
  return out;
}

}  // namespace

std::vector<std::array<Vec3, 3>> read_stl(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw StlError(path + ": cannot open");
  std::ostringstream ss;
  ss << in.rdbuf();
  const std::string data = ss.str();
  if (data.empty()) throw StlError(path + ": empty file");
  // Binary: 80-byte header, uint32 count, 50 bytes per facet. A file whose size matches that
  // is binary even if its header starts with "solid" (many exporters write that).
  std::vector<std::array<Vec3, 3>> out;
  bool binary = false;
  if (data.size() >= 84) {
    std::uint32_t n = 0;
    std::memcpy(&n, data.data() + 80, 4);
    binary = data.size() == 84 + 50ull * n;
  }
  if (!binary && data.compare(0, 5, "solid") != 0)
    throw StlError(path + ": not an STL file (neither ASCII \"solid ...\" nor a binary size of 84 + 50 n bytes)");
  if (binary) {
    std::uint32_t n = 0;
    std::memcpy(&n, data.data() + 80, 4);
    out.reserve(n);
    for (std::uint32_t f = 0; f < n; ++f) {
      const char* r = data.data() + 84 + 50ull * f + 12;  // skip the facet normal
      std::array<Vec3, 3> t;
      for (int c = 0; c < 3; ++c) {
        float xyz[3];
        std::memcpy(xyz, r + 12 * c, 12);
        t[c] = Vec3(xyz[0], xyz[1], xyz[2]);
        if (!finite(t[c])) throw StlError(path + ": non-finite vertex in facet " + std::to_string(f + 1));
      }
      out.push_back(t);
    }
  } else {
    out = read_ascii(path, data);
  }
  if (out.empty()) throw StlError(path + ": no triangles");
  return out;
}

void write_stl(const std::string& path, const std::vector<std::array<Vec3, 3>>& triangles, const std::string& name) {
  std::ostringstream o;
  o.precision(17);
  o << "solid " << name << "\n";
  for (const auto& t : triangles) {
    Vec3 n = (t[1] - t[0]).cross(t[2] - t[0]);
    if (n.norm() > 0) n.normalize();
    o << "  facet normal " << n.x() << " " << n.y() << " " << n.z() << "\n    outer loop\n";
    for (const Vec3& c : t) o << "      vertex " << c.x() << " " << c.y() << " " << c.z() << "\n";
    o << "    endloop\n  endfacet\n";
  }
  o << "endsolid " << name << "\n";
  try {
    write_file_atomically(path, o.str());
  } catch (const OutputError& e) {
    throw StlError(e.what());
  }
}

FacetMesh FacetMesh::build(const std::vector<std::array<Vec3, 3>>& triangles, std::size_t* dropped) {
  FacetMesh m;
  // Weld exact duplicates (STL stores every corner per facet).
  std::map<std::array<double, 3>, std::uint32_t> index;
  auto id = [&](const Vec3& p) {
    const std::array<double, 3> key{p.x(), p.y(), p.z()};
    auto [it, fresh] = index.emplace(key, static_cast<std::uint32_t>(m.v.size()));
    if (fresh) m.v.push_back(p);
    return it->second;
  };
  std::size_t drop = 0;
  for (const auto& t : triangles) {
    const std::array<std::uint32_t, 3> f{id(t[0]), id(t[1]), id(t[2])};
    const double scale = std::max({(t[1] - t[0]).norm(), (t[2] - t[0]).norm(), (t[2] - t[1]).norm()});
    if (f[0] == f[1] || f[1] == f[2] || f[0] == f[2] ||
        !((t[1] - t[0]).cross(t[2] - t[0]).norm() > 1e-12 * scale * scale)) {
      ++drop;
      continue;
    }
    m.tri.push_back(f);
  }
  if (dropped) *dropped = drop;
  const std::size_t nt = m.tri.size();
  m.tri_lo.resize(nt);
  m.tri_hi.resize(nt);
  for (std::size_t t = 0; t < nt; ++t) {
    const Vec3 &a = m.v[m.tri[t][0]], &b = m.v[m.tri[t][1]], &c = m.v[m.tri[t][2]];
    m.tri_lo[t] = a.cwiseMin(b).cwiseMin(c);
    m.tri_hi[t] = a.cwiseMax(b).cwiseMax(c);
  }
  // Edges: the far corners of every triangle sharing each edge.
  std::map<std::pair<std::uint32_t, std::uint32_t>, std::vector<std::uint32_t>> far;
  for (std::size_t t = 0; t < nt; ++t)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = m.tri[t][k], b = m.tri[t][(k + 1) % 3];
      far[{std::min(a, b), std::max(a, b)}].push_back(m.tri[t][(k + 2) % 3]);
    }
  m.edge_off.assign(3 * nt + 1, 0);
  for (std::size_t t = 0; t < nt; ++t)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = m.tri[t][k], b = m.tri[t][(k + 1) % 3];
      const auto& f = far[{std::min(a, b), std::max(a, b)}];
      m.edge_far.insert(m.edge_far.end(), f.begin(), f.end());
      m.edge_off[3 * t + k + 1] = static_cast<std::uint32_t>(m.edge_far.size());
    }
  // Vertices: their neighbours along triangle edges.
  std::vector<std::vector<std::uint32_t>> nb(m.v.size());
  for (const auto& f : m.tri)
    for (int k = 0; k < 3; ++k) {
      nb[f[k]].push_back(f[(k + 1) % 3]);
      nb[f[k]].push_back(f[(k + 2) % 3]);
    }
  m.vert_off.assign(m.v.size() + 1, 0);
  for (std::size_t i = 0; i < m.v.size(); ++i) {
    std::sort(nb[i].begin(), nb[i].end());
    nb[i].erase(std::unique(nb[i].begin(), nb[i].end()), nb[i].end());
    m.vert_nb.insert(m.vert_nb.end(), nb[i].begin(), nb[i].end());
    m.vert_off[i + 1] = static_cast<std::uint32_t>(m.vert_nb.size());
  }
  return m;
}

Vec3 FacetMesh::lo() const {
  Vec3 l = Vec3::Constant(INFINITY);
  for (const Vec3& t : tri_lo) l = l.cwiseMin(t);
  return l;
}
Vec3 FacetMesh::hi() const {
  Vec3 h = Vec3::Constant(-INFINITY);
  for (const Vec3& t : tri_hi) h = h.cwiseMax(t);
  return h;
}

void FacetMesh::build_grid(double cell_size) {
  const Vec3 l = lo(), h = hi();
  const Vec3 ext = (h - l).cwiseMax(Vec3::Constant(1e-12));
  // Bounded cell count (2^21): a fine grid on a huge container would cost more memory than
  // the facet tests it saves.
  cell = std::max(cell_size, 1e-12);
  while ((ext / cell).array().ceil().prod() > double(1 << 21)) cell *= 1.5;
  origin = l;
  for (int d = 0; d < 3; ++d) dims[d] = std::max(1, static_cast<int>(std::ceil(ext[d] / cell)));
  const std::size_t nc = static_cast<std::size_t>(dims[0]) * dims[1] * dims[2];
  auto range = [&](const Vec3& a, const Vec3& b, int d, int* i0, int* i1) {
    *i0 = std::clamp(static_cast<int>(std::floor((a[d] - origin[d]) / cell)), 0, dims[d] - 1);
    *i1 = std::clamp(static_cast<int>(std::floor((b[d] - origin[d]) / cell)), 0, dims[d] - 1);
  };
  std::vector<std::uint32_t> count(nc + 1, 0);
  for (int pass = 0; pass < 2; ++pass) {
    for (std::size_t t = 0; t < tri.size(); ++t) {
      int a[3], b[3];
      for (int d = 0; d < 3; ++d) range(tri_lo[t], tri_hi[t], d, &a[d], &b[d]);
      for (int i = a[0]; i <= b[0]; ++i)
        for (int j = a[1]; j <= b[1]; ++j)
          for (int k = a[2]; k <= b[2]; ++k) {
            const std::size_t c = (static_cast<std::size_t>(i) * dims[1] + j) * dims[2] + k;
            if (pass == 0) ++count[c + 1];
            else cell_tri[count[c]++] = static_cast<std::uint32_t>(t);
          }
    }
    if (pass == 0) {
      for (std::size_t c = 0; c < nc; ++c) count[c + 1] += count[c];
      cell_off = count;
      cell_tri.assign(count[nc], 0);
    }
  }
}

bool FacetMesh::feature_accepts(std::uint32_t t, bool vertex, const Vec3& point, const Vec3& m) const {
  const auto& f = tri[t];
  // Tolerance: a flat seam's own normal (m . (u - v) = 0) is accepted; the contact then
  // merges with the neighbour's face contact (same normal).
  auto away = [&](const Vec3& v, const Vec3& u) { return m.dot(u - v) <= 1e-9 * (u - v).norm(); };
  if (vertex) {
    int best = 0;
    double d = INFINITY;
    for (int k = 0; k < 3; ++k)
      if (const double dk = (v[f[k]] - point).squaredNorm(); dk < d) d = dk, best = k;
    const std::uint32_t i = f[best];
    for (std::uint32_t e = vert_off[i]; e < vert_off[i + 1]; ++e)
      if (!away(v[i], v[vert_nb[e]])) return false;
    return true;
  }
  int best = 0;
  double d = INFINITY;
  for (int k = 0; k < 3; ++k) {
    const Vec3 &a = v[f[k]], &b = v[f[(k + 1) % 3]];
    const Vec3 e = b - a;
    const double s = std::clamp((point - a).dot(e) / e.squaredNorm(), 0.0, 1.0);
    if (const double dk = (a + s * e - point).squaredNorm(); dk < d) d = dk, best = k;
  }
  const Vec3& a = v[f[best]];
  for (std::uint32_t e = edge_off[3 * t + best]; e < edge_off[3 * t + best + 1]; ++e)
    if (!away(a, v[edge_far[e]])) return false;
  return true;
}

bool FacetMesh::ball_clear(const Vec3& x, double r) const {
  bool clear = true;
  const double r2 = r * r;
  for_each_candidate(x - Vec3::Constant(r), x + Vec3::Constant(r), [&](std::uint32_t t) {
    if (!clear) return;
    int keep = 0;
    const Vec3 near = contact::gjk_detail::Simplex::triangle(v[tri[t][0]] - x, v[tri[t][1]] - x, v[tri[t][2]] - x, &keep);
    if (near.squaredNorm() <= r2) clear = false;
  });
  return clear;
}

std::size_t FacetMesh::open_edges() const {
  std::size_t open = 0;
  for (std::size_t e = 0; e + 1 < edge_off.size(); ++e) open += edge_off[e + 1] - edge_off[e] != 2;
  return open;
}

bool FacetMesh::contains(const Vec3& x) const {
  // Ray-triangle crossings (Moller-Trumbore), counting hits at s > 0.
  auto crossings = [&](const Vec3& dir) {
    int n = 0;
    for (const auto& f : tri) {
      const Vec3 &a = v[f[0]], e1 = v[f[1]] - a, e2 = v[f[2]] - a;
      const Vec3 p = dir.cross(e2);
      const double det = e1.dot(p);
      if (det == 0) continue;  // the ray runs in the facet's plane
      const double inv = 1 / det;
      const Vec3 s = x - a;
      const double u = s.dot(p) * inv;
      if (u < 0 || u > 1) continue;
      const Vec3 q = s.cross(e1);
      const double w = dir.dot(q) * inv;
      if (w < 0 || u + w > 1) continue;
      if (e2.dot(q) * inv > 0) ++n;
    }
    return n;
  };
  int inside = 0;
  for (const Vec3& d : {Vec3(0.5257, 0.6015, 0.6015 + 1e-3), Vec3(-0.7071, 0.2113, -0.6746), Vec3(0.1318, -0.9524, 0.2748)})
    inside += crossings(d) % 2;
  return inside >= 2;
}

// ---- the world's mesh phase ------------------------------------------------------------

void World::init_mesh_walls() {
  mesh_contacts_ = MeshContacts{};
  double rmax = 0;
  for (double r : p.radius) rmax = std::max(rmax, r);
  for (std::size_t w = 0; w < walls_.size(); ++w) {
    Wall& W = walls_[w];
    if (W.kind != Wall::Kind::Mesh) continue;
    if (!W.mesh) throw std::invalid_argument("mesh wall '" + W.name + "' has no mesh");
    // Cells about a particle diameter: a query touches at most 8 cells.
    auto m = std::make_shared<FacetMesh>(*W.mesh);
    m->build_grid(rmax > 0 ? 2 * rmax : 0.1 * (m->hi() - m->lo()).maxCoeff());
    W.mesh = m;
    mesh_contacts_.wall.push_back(static_cast<int>(w));
  }
  const std::size_t nm = mesh_contacts_.size(), n = p.size();
  mesh_contacts_.cur.assign(nm * n * MeshContacts::kSlots, MeshContacts::Slot{});
  mesh_contacts_.prev = mesh_contacts_.cur;
  mesh_contacts_.count.assign(nm * n, 0);
  mesh_contacts_.prev_count.assign(nm * n, 0);
}

void World::permute_mesh_contacts(const std::vector<std::uint32_t>& perm) {
  const std::size_t nm = mesh_contacts_.size(), n = p.size();
  if (nm == 0) return;
  constexpr int S = MeshContacts::kSlots;
  std::vector<MeshContacts::Slot> slots(mesh_contacts_.cur.size());
  std::vector<std::uint8_t> count(mesh_contacts_.count.size());
  for (std::size_t m = 0; m < nm; ++m)
    for (std::size_t k = 0; k < n; ++k) {
      const std::size_t to = m * n + k, from = m * n + perm[k];
      count[to] = mesh_contacts_.count[from];
      std::copy_n(mesh_contacts_.cur.begin() + from * S, S, slots.begin() + to * S);
    }
  mesh_contacts_.cur.swap(slots);
  mesh_contacts_.count.swap(count);
}

void World::mesh_phase() {
  const std::size_t nm = mesh_contacts_.size();
  if (nm == 0) return;
  constexpr int S = MeshContacts::kSlots;
  const std::size_t n = p.size();
  // This step's contacts go to `cur`; last step's (the history) are in `prev`.
  mesh_contacts_.prev.swap(mesh_contacts_.cur);
  mesh_contacts_.prev_count.swap(mesh_contacts_.count);
  const bool hertz = law.normal == NormalModel::Hertz;
  const bool tdamp = law.tangential_damping;
  const double dt = opt.dt;
  long long touching = 0, dropped = 0, supp = 0;
  for (std::size_t mi = 0; mi < nm; ++mi) {
    const Wall& W = walls_[mesh_contacts_.wall[mi]];
    const FacetMesh& M = *W.mesh;
    // A turning mesh: facets to the world as Rm v + T, a particle to mesh coordinates as
    // Rm^T (x - T) (there the grid is; a ball stays a ball, so the query box is exact). A
    // mesh that does not turn keeps the plain translation (the same bits as before).
    const bool turning = W.rotates();
    const Mat3 Rm = W.rot, Rt = W.rot.transpose();
    const Vec3 T = W.shift();
    const bool fric = [&] {
      for (std::size_t m = 0; m < materials.materials.size(); ++m) {
        const PairParams& pp = materials.pair(m, W.material);
        if (pp.friction > 0 && (pp.kt > 0 || pp.g_star > 0)) return true;
      }
      return false;
    }();
#pragma omp parallel for schedule(dynamic, 64) reduction(+ : touching, dropped, supp) if (static_cast<std::ptrdiff_t>(n) > par_min())
    for (std::ptrdiff_t kk = 0; kk < static_cast<std::ptrdiff_t>(owned()); ++kk) {  // a ghost's: its owner's
      const std::size_t k = static_cast<std::size_t>(kk), base = mi * n + k;
      MeshContacts::Slot* out = &mesh_contacts_.cur[base * S];
      const MeshContacts::Slot* old = &mesh_contacts_.prev[base * S];
      const int nold = mesh_contacts_.prev_count[base];
      int nout = 0;
      const double R = p.radius[k];
      const Vec3 c = turning ? Vec3(Rt * (p.x[k] - T)) : Vec3(p.x[k] - W.point);  // mesh coordinates
      const PosedShape ps = posed(k);
      const contact::Bound& bnd = shapes_[p.shape[k]].bound;
      M.for_each_candidate(c - Vec3::Constant(R), c + Vec3::Constant(R), [&](std::uint32_t t) {
        const auto& f = M.tri[t];
        Vec3 a, b, d;
        if (turning) {
          a = Rm * M.v[f[0]] + T, b = Rm * M.v[f[1]] + T, d = Rm * M.v[f[2]] + T;
        } else {
          a = M.v[f[0]] + W.point, b = M.v[f[1]] + W.point, d = M.v[f[2]] + W.point;
        }
        Vec3 warm = Vec3::Zero();
        for (int s = 0; s < nold; ++s)
          if (old[s].facet == t) warm = old[s].warm;
        const contact::Result r = contact::collide_triangle(ps, a, b, d, opt.detector, &warm, &bnd);
        supp += r.support_calls;
        if (!r.touching || !(r.depth > 0)) return;
        const Vec3 m = -r.normal;  // wall -> particle
        if (r.feature == contact::Feature::Edge || r.feature == contact::Feature::Vertex) {
          const bool vertex = r.feature == contact::Feature::Vertex;
          if (turning ? !M.feature_accepts(t, vertex, Rt * (r.point_b - T), Rt * m)
                      : !M.feature_accepts(t, vertex, r.point_b - W.point, m))
            return;
        }
        // One contact per normal: the deepest.
        for (int s = 0; s < nout; ++s)
          if (out[s].normal.dot(m) > kSameNormal) {
            if (r.depth > out[s].depth) {
              out[s].depth = r.depth, out[s].facet = t, out[s].warm = warm;
              out[s].point = 0.5 * (r.point_a + r.point_b);
            }
            return;
          }
        if (nout == S) {
          ++dropped;
          return;
        }
        MeshContacts::Slot& o = out[nout++];
        o = MeshContacts::Slot{};
        o.normal = m;
        o.depth = r.depth;
        o.facet = t;
        o.warm = warm;
        o.point = 0.5 * (r.point_a + r.point_b);
      });
      // Forces, with the spring history of the same facet, else of a contact with the
      // same normal (a grain rolling over a flat seam keeps its spring).
      const ShapeEntry& A = shapes_[p.shape[k]];
      const PairParams& pp = materials.pair(p.material[k], W.material);
      Vec3 F = Vec3::Zero(), T = Vec3::Zero();
      for (int s = 0; s < nout; ++s) {
        MeshContacts::Slot& o = out[s];
        if (fric) {
          int h = -1;
          for (int q = 0; q < nold && h < 0; ++q)
            if (old[q].facet == o.facet) h = q;
          for (int q = 0; q < nold && h < 0; ++q)
            if (old[q].normal.dot(o.normal) > 0.99) h = q;
          o.spring = h >= 0 ? old[h].spring : Vec3::Zero();
        }
        const Vec3 r = o.point - p.x[k];
        // The wall's velocity at the contact point (v + w x (x - pivot) on a turning mesh).
        const Vec3 vrel = (p.v[k] + p.omega[k].cross(r)) - (turning ? W.velocity_at(o.point) : W.velocity);
        const double rstar = hertz ? A.equivalent_radius() : 0.0;
        const WallLawOut law_out =
            wall_law(pp, hertz, tdamp, rstar, p.mass[k], o.depth, o.normal, vrel, dt, fric ? &o.spring : nullptr);
        o.force = law_out.force;
        o.fn = law_out.fn;
        o.kn = law_out.kn;
        F += law_out.force;
        T += r.cross(law_out.force);
        if (pp.rolling > 0) {
          // Against the rolling relative to the wall: a grain turning with a turning mesh
          // (carried along, w = the mesh's) does not roll on it.
          if (turning) {
            const Vec3 wr = p.omega[k] - W.angular_velocity;
            const double wn = wr.norm();
            if (wn > 0) T -= (pp.rolling * R * law_out.fn / wn) * wr;
          } else {
            const double wn = p.omega[k].norm();
            if (wn > 0) T -= (pp.rolling * R * law_out.fn / wn) * p.omega[k];
          }
        }
      }
      mesh_contacts_.count[base] = static_cast<std::uint8_t>(nout);
      touching += nout;
      p.f[k] += F;
      p.t[k] += T;
    }
  }
  stats.wall_contacts += touching;
  stats.support_calls += supp;
  mesh_contacts_.dropped += dropped;
  // Per-wall sums (exact: World::finish_wall_sums).
  for (std::size_t mi = 0; mi < nm; ++mi) {
    const std::size_t w = static_cast<std::size_t>(mesh_contacts_.wall[mi]);
    for (std::size_t k = 0; k < owned(); ++k) {
      const std::size_t base = mi * n + k;
      for (int s = 0; s < mesh_contacts_.count[base]; ++s) {
        const MeshContacts::Slot& o = mesh_contacts_.cur[base * S + s];
        wall_force_sum_[w].add(-o.force);
        wall_stiffness_sum_[w].add(o.kn);
        ++wall_contact_count_[w];
      }
    }
  }
}

Vec3 World::mesh_torque(std::size_t wall) const {
  constexpr int S = MeshContacts::kSlots;
  const std::size_t n = p.size();
  ExactSum3 T;
  for (std::size_t mi = 0; mi < mesh_contacts_.size(); ++mi) {
    if (static_cast<std::size_t>(mesh_contacts_.wall[mi]) != wall) continue;
    const Wall& W = walls_[wall];
    const Vec3 pivot = W.point + W.centre;
    for (std::size_t k = 0; k < owned(); ++k)
      for (int s = 0; s < mesh_contacts_.count[mi * n + k]; ++s) {
        const MeshContacts::Slot& o = mesh_contacts_.cur[(mi * n + k) * S + s];
        T.add(-(o.point - pivot).cross(o.force));  // o.force acts on the grain
      }
  }
  return total(T);
}

}  // namespace grains::dem
