// The domain decomposition (domain.h): partition, ghost exchange, migration, gathering.
#include "dem/domain.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <numeric>
#include <stdexcept>
#include <string>

#include "dem/balance.h"

namespace grains::dem {

namespace {

// Rows travel as bytes: every column's element copied as it is (the same build on every rank).
struct Bytes {
  std::vector<char>& b;
  template <class T>
  void put(const T& v) {
    const std::size_t o = b.size();
    b.resize(o + sizeof(T));
    std::memcpy(b.data() + o, &v, sizeof(T));
  }
};
struct Cursor {
  const char* p;
  const char* end;
  template <class T>
  T get() {
    if (p + sizeof(T) > end) throw std::logic_error("domain decomposition: a message ended early");
    T v;
    std::memcpy(&v, p, sizeof(T));
    p += sizeof(T);
    return v;
  }
  bool done() const { return p >= end; }
};

// A pair's key by its grains' ids (i's id below j's: World::orient).
inline std::uint64_t id_key(std::int64_t a, std::int64_t b) {
  return (static_cast<std::uint64_t>(a) << 32) | static_cast<std::uint64_t>(b);
}

struct Timer {
  double& total;
  std::chrono::steady_clock::time_point t0 = std::chrono::steady_clock::now();
  explicit Timer(double& t) : total(t) {}
  ~Timer() { total += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); }
};

}  // namespace

// What World keeps per grain besides its particle row: its plane-wall contacts (one row per
// wall) and its facet-wall contacts (slots and count per mesh wall), and, for a grain that
// migrates, its pairs' state. The functions below are World's friends' (Decomposition's).
struct GrainRows {
  static void put_particle(Bytes& o, const Particles& p, std::size_t k) {
    Particles::columns(
        [&](const ColumnInfo&, const auto& col) {
          using T = typename std::decay_t<decltype(col)>::value_type;
          o.put(k < col.size() ? col[k] : column_fill<T>());
        },
        p);
  }
  static void get_particle(Cursor& in, Particles& p, std::size_t k) {
    Particles::columns(
        [&](const ColumnInfo&, auto& col) {
          using T = typename std::decay_t<decltype(col)>::value_type;
          col[k] = in.get<T>();
        },
        p);
  }
  static void copy_particle(Particles& to, std::size_t kt, const Particles& from, std::size_t kf) {
    Particles::columns(
        [&](const ColumnInfo&, auto& dst, const auto& src) {
          using T = typename std::decay_t<decltype(dst)>::value_type;
          dst[kt] = kf < src.size() ? src[kf] : column_fill<T>();
        },
        to, from);
  }
  // Which optional columns the world keeps: by what it uses, the same on every rank (a
  // store's emptiness is not: a rank without pairs or grains has empty columns).
  struct Optional {
    bool pair_spring, plane_spring, cache, carry;
    bool pair(ColumnInfo::Only o) const {
      return o == ColumnInfo::Always || (o == ColumnInfo::Friction && pair_spring) ||
             (o == ColumnInfo::SupportCache && cache) || (o == ColumnInfo::Carry && carry);
    }
    bool plane(ColumnInfo::Only o) const {
      return o == ColumnInfo::Always || (o == ColumnInfo::Friction && plane_spring) || (o == ColumnInfo::SupportCache && cache);
    }
  };
  static Optional optional(const World& w) {
    return {w.materials.any_friction, w.wall_friction(), w.uses_support_cache(), w.uses_carry()};
  }
  // Plane rows of grain k of a store of n rows, for every wall.
  static void put_plane(Bytes& o, const Optional& f, const PlaneContacts& pc, std::size_t nw, std::size_t n, std::size_t k) {
    pc.for_each_column([&](const ColumnInfo& c, const auto& col) {
      using T = typename std::decay_t<decltype(col)>::value_type;
      if (!f.plane(c.only)) return;
      for (std::size_t w = 0; w < nw; ++w) o.put(w * n + k < col.size() ? col[w * n + k] : column_fill<T>());
    });
  }
  static void get_plane(Cursor& in, const Optional& f, PlaneContacts& pc, std::size_t nw, std::size_t n, std::size_t k) {
    pc.for_each_column([&](const ColumnInfo& c, auto& col) {
      using T = typename std::decay_t<decltype(col)>::value_type;
      if (!f.plane(c.only)) return;
      for (std::size_t w = 0; w < nw; ++w) col[w * n + k] = in.get<T>();
    });
  }
  static void copy_plane(PlaneContacts& to, std::size_t nt, std::size_t kt, const PlaneContacts& from, std::size_t nf,
                         std::size_t kf, std::size_t nw) {
    PlaneContacts::columns(
        [&](const ColumnInfo&, auto& dst, const auto& src) {
          if (dst.empty() || src.empty()) return;
          for (std::size_t w = 0; w < nw; ++w) dst[w * nt + kt] = src[w * nf + kf];
        },
        to, from);
  }
  static void put_mesh(Bytes& o, const MeshContacts& mc, std::size_t n, std::size_t k) {
    for (std::size_t m = 0; m < mc.size(); ++m) {
      const std::size_t e = m * n + k;
      o.put(mc.count[e]);
      // Slots beyond the count are unused (what an earlier step left there): sent as empty,
      // so that a grain's state does not depend on its history of layouts.
      for (int s = 0; s < MeshContacts::kSlots; ++s)
        o.put(s < mc.count[e] ? mc.cur[e * MeshContacts::kSlots + s] : MeshContacts::Slot{});
    }
  }
  static void get_mesh(Cursor& in, MeshContacts& mc, std::size_t n, std::size_t k) {
    for (std::size_t m = 0; m < mc.size(); ++m) {
      const std::size_t e = m * n + k;
      mc.count[e] = in.get<std::uint8_t>();
      for (int s = 0; s < MeshContacts::kSlots; ++s) mc.cur[e * MeshContacts::kSlots + s] = in.get<MeshContacts::Slot>();
    }
  }
  static void copy_mesh(MeshContacts& to, std::size_t nt, std::size_t kt, const MeshContacts& from, std::size_t nf,
                        std::size_t kf) {
    for (std::size_t m = 0; m < to.size(); ++m) {
      const std::uint8_t c = from.count[m * nf + kf];
      to.count[m * nt + kt] = c;
      for (int s = 0; s < MeshContacts::kSlots; ++s)  // the unused slots empty (put_mesh)
        to.cur[(m * nt + kt) * MeshContacts::kSlots + static_cast<std::size_t>(s)] =
            s < c ? from.cur[(m * nf + kf) * MeshContacts::kSlots + static_cast<std::size_t>(s)] : MeshContacts::Slot{};
    }
  }
  static void size_mesh(MeshContacts& mc, std::size_t n) {
    const std::size_t nm = mc.size();
    mc.cur.assign(nm * n * MeshContacts::kSlots, MeshContacts::Slot{});
    mc.prev = mc.cur;
    mc.count.assign(nm * n, 0);
    mc.prev_count.assign(nm * n, 0);
  }
  // Empty stores of n rows shaped like w's (the same optional columns, the same mesh walls).
  static void make_stores(const World& w, std::size_t n, Particles& p, PlaneContacts& pc, MeshContacts& mc) {
    p.resize(n);
    const Optional f = optional(w);
    pc.reset(w.walls_.size() * n, f.plane_spring, f.cache);
    mc.wall = w.mesh_contacts_.wall;
    mc.dropped = w.mesh_contacts_.dropped;
    size_mesh(mc, n);
  }
  // A pair's state (every column but i, j), with its grains' ids first.
  static void put_pair(Bytes& o, const Optional& f, const PairStore& s, std::size_t k, std::int64_t id_i, std::int64_t id_j) {
    o.put(id_i);
    o.put(id_j);
    s.for_each_column([&](const ColumnInfo& c, const auto& col) {
      using T = typename std::decay_t<decltype(col)>::value_type;
      if (!c.key && f.pair(c.only)) o.put(k < col.size() ? col[k] : column_fill<T>());
    });
  }
  static void get_pair(Cursor& in, const Optional& f, PairStore& s, std::size_t k) {
    s.for_each_column([&](const ColumnInfo& c, auto& col) {
      using T = typename std::decay_t<decltype(col)>::value_type;
      if (!c.key && f.pair(c.only)) col[k] = in.get<T>();
    });
  }
};

int Decomposition::owner(const Vec3& x) const {
  int n = 0;
  while (tree[static_cast<std::size_t>(n)].rank < 0) {
    const Node& nd = tree[static_cast<std::size_t>(n)];
    n = x[nd.axis] < nd.cut ? nd.left : nd.right;
  }
  return tree[static_cast<std::size_t>(n)].rank;
}

double Decomposition::box_distance2(int r, const Vec3& x) const {
  const Vec3 c = x.cwiseMax(box_lo[static_cast<std::size_t>(r)]).cwiseMin(box_hi[static_cast<std::size_t>(r)]);
  return (x - c).squaredNorm();
}

void Decomposition::partition(const std::vector<Vec3>& x, const std::vector<double>& cost,
                              const std::vector<std::int64_t>& id) {
  // Recursive coordinate bisection: split the grains along their longest extent where the
  // cost on each side is in proportion to the ranks on it; the same input gives the same
  // cuts on every rank (ties broken by id).
  tree.clear();
  const int R = ranks();
  box_lo.assign(static_cast<std::size_t>(R), Vec3::Constant(-INFINITY));
  box_hi.assign(static_cast<std::size_t>(R), Vec3::Constant(INFINITY));
  std::vector<std::uint32_t> all(x.size());
  std::iota(all.begin(), all.end(), 0u);
  struct Task {
    std::vector<std::uint32_t> idx;
    int r0, r1;
    Vec3 lo, hi;
    int node;
  };
  tree.push_back(Node{});
  std::vector<Task> todo;
  todo.push_back({std::move(all), 0, R, Vec3::Constant(-INFINITY), Vec3::Constant(INFINITY), 0});
  while (!todo.empty()) {
    Task t = std::move(todo.back());
    todo.pop_back();
    if (t.r1 - t.r0 == 1) {
      tree[static_cast<std::size_t>(t.node)].rank = t.r0;
      box_lo[static_cast<std::size_t>(t.r0)] = t.lo;
      box_hi[static_cast<std::size_t>(t.r0)] = t.hi;
      continue;
    }
    int axis = 0;
    if (!t.idx.empty()) {
      Vec3 lo = x[t.idx[0]], hi = lo;
      for (std::uint32_t k : t.idx) lo = lo.cwiseMin(x[k]), hi = hi.cwiseMax(x[k]);
      (hi - lo).maxCoeff(&axis);
    }
    std::sort(t.idx.begin(), t.idx.end(), [&](std::uint32_t a, std::uint32_t b) {
      return x[a][axis] < x[b][axis] || (x[a][axis] == x[b][axis] && id[a] < id[b]);
    });
    const int left_ranks = (t.r1 - t.r0) / 2;
    double total = 0;
    for (std::uint32_t k : t.idx) total += cost[k];
    const double target = total * left_ranks / (t.r1 - t.r0);
    std::size_t m = 0;
    double acc = 0;
    while (m < t.idx.size() && acc + 0.5 * cost[t.idx[m]] < target) acc += cost[t.idx[m++]];
    // The cut between the last grain on the left and the first on the right; with no grain on
    // one side, beyond the extreme one.
    double cut;
    if (t.idx.empty()) cut = 0;
    else if (m == 0) cut = x[t.idx[0]][axis];
    else if (m == t.idx.size()) cut = std::nextafter(x[t.idx[m - 1]][axis], INFINITY);
    else cut = 0.5 * (x[t.idx[m - 1]][axis] + x[t.idx[m]][axis]);
    // A centre exactly on the cut goes right (owner()); keep the left side strictly below.
    while (m > 0 && !(x[t.idx[m - 1]][axis] < cut)) --m;
    const int node = t.node;
    tree[static_cast<std::size_t>(node)].axis = axis;
    tree[static_cast<std::size_t>(node)].cut = cut;
    tree.push_back(Node{});
    tree.push_back(Node{});
    const int l = static_cast<int>(tree.size()) - 2, r = l + 1;
    tree[static_cast<std::size_t>(node)].left = l;
    tree[static_cast<std::size_t>(node)].right = r;
    Vec3 lhi = t.hi, rlo = t.lo;
    lhi[axis] = cut;
    rlo[axis] = cut;
    std::vector<std::uint32_t> li(t.idx.begin(), t.idx.begin() + static_cast<std::ptrdiff_t>(m));
    std::vector<std::uint32_t> ri(t.idx.begin() + static_cast<std::ptrdiff_t>(m), t.idx.end());
    todo.push_back({std::move(li), t.r0, t.r0 + left_ranks, t.lo, lhi, l});
    todo.push_back({std::move(ri), t.r0 + left_ranks, t.r1, rlo, t.hi, r});
  }
}

namespace {
// A grain's modelled cost: its share of its pairs' (the contact loop's weights, pair_cost in
// balance.h), plus its own integration.
std::vector<double> grain_costs(const World& w, std::size_t n) {
  std::vector<double> c(n, 1.0);
  const PairStore& s = w.pairs();
  const Particles& p = w.particles();
  for (std::size_t k = 0; k < s.size(); ++k) {
    const double pc = pair_cost(s.touching[k], p.sphere[s.i[k]] && p.sphere[s.j[k]]);
    if (s.i[k] < n) c[s.i[k]] += 0.5 * pc;
    if (s.j[k] < n) c[s.j[k]] += 0.5 * pc;
  }
  return c;
}
}  // namespace

void Decomposition::distribute(World& w) {
  const std::size_t n = w.p.size();
  for (std::size_t k = 0; k < n; ++k)
    if (w.p.id[k] < 0 || w.p.id[k] >= (std::int64_t{1} << 32))
      throw std::invalid_argument("domain decomposition: grain id " + std::to_string(w.p.id[k]) + " is beyond 2^32");
  if (w.ghosts_ != 0) throw std::logic_error("distribute: the world is already distributed");
  partition(w.p.x.vector(), grain_costs(w, n), w.p.id.vector());
  const int me = rank(), R = ranks();
  // Every rank holds the whole world: each finds every rank's grains and ghosts itself.
  std::vector<int> own(n);
  for (std::size_t k = 0; k < n; ++k) own[k] = owner(w.p.x[k]);
  // Rank r's ghosts: the partners of r's grains in the neighbour list that r does not own.
  std::vector<std::vector<std::uint32_t>> ghosts_of(static_cast<std::size_t>(R));
  {
    std::vector<std::vector<std::uint8_t>> need(static_cast<std::size_t>(R), std::vector<std::uint8_t>(n, 0));
    for (std::size_t k = 0; k < w.pairs_.size(); ++k) {
      const std::uint32_t i = w.pairs_.i[k], j = w.pairs_.j[k];
      if (own[i] != own[j]) {
        need[static_cast<std::size_t>(own[i])][j] = 1;
        need[static_cast<std::size_t>(own[j])][i] = 1;
      }
    }
    // In id order, so that sender and receiver agree.
    std::vector<std::uint32_t> by_id(n);
    std::iota(by_id.begin(), by_id.end(), 0u);
    std::sort(by_id.begin(), by_id.end(), [&](std::uint32_t a, std::uint32_t b) { return w.p.id[a] < w.p.id[b]; });
    for (int r = 0; r < R; ++r)
      for (std::uint32_t k : by_id)
        if (need[static_cast<std::size_t>(r)][k]) ghosts_of[static_cast<std::size_t>(r)].push_back(k);
  }
  // The new rows: own grains (in their present order), then ghosts by owner rank.
  std::vector<std::uint32_t> rows;
  for (std::size_t k = 0; k < n; ++k)
    if (own[k] == me) rows.push_back(static_cast<std::uint32_t>(k));
  const std::size_t n_own = rows.size();
  ghost_begin.assign(static_cast<std::size_t>(R) + 1, 0);
  for (int r = 0; r < R; ++r) {
    ghost_begin[static_cast<std::size_t>(r)] = rows.size();
    if (r != me)
      for (std::uint32_t k : ghosts_of[static_cast<std::size_t>(me)])
        if (own[k] == r) rows.push_back(k);
  }
  ghost_begin[static_cast<std::size_t>(R)] = rows.size();
  // What this rank sends each step: its grains among rank r's ghosts, in r's order.
  std::vector<std::uint32_t> local_of(n, UINT32_MAX);
  for (std::size_t k = 0; k < rows.size(); ++k) local_of[rows[k]] = static_cast<std::uint32_t>(k);
  send_rows.assign(static_cast<std::size_t>(R), {});
  for (int r = 0; r < R; ++r)
    if (r != me)
      for (std::uint32_t k : ghosts_of[static_cast<std::size_t>(r)])
        if (own[k] == me) send_rows[static_cast<std::size_t>(r)].push_back(local_of[k]);
  w.keep_rows(rows, n_own);
  // The counters a run carries (a resumed run brings the whole run's) are sums over the
  // ranks' grains and pairs: rank 0 keeps what came before, the others count from zero.
  if (me != 0) {
    StepStats& s = w.stats;
    s.touching_pairs = s.wall_contacts = s.narrow_calls = s.support_calls = s.reused_supports = 0;
    s.total_narrow_calls = s.total_support_calls = s.total_touching = s.total_reused = 0;
    CarryStats& c = w.carry;
    c.carried = c.checks = c.over = c.apart = 0;
    c.depth_sum = 0;
  }
}

void Decomposition::exchange_ghosts(World& w) {
  Timer t(seconds);
  const int R = ranks();
  out.resize(static_cast<std::size_t>(R));
  const Particles& p = w.p;
  // The same fields on every rank (a rank may hold no grain): rotation caches and motion
  // bounds exist in worlds with non-spherical grains only.
  const bool shaped = !w.all_spheres_, moving = !w.all_spheres_;
  for (int r = 0; r < R; ++r) {
    std::vector<char>& b = out[static_cast<std::size_t>(r)];
    b.clear();
    Bytes o{b};
    for (std::uint32_t k : send_rows[static_cast<std::size_t>(r)]) {
      o.put(p.x[k]);
      o.put(p.v[k]);
      o.put(p.omega[k]);
      o.put(p.q[k]);
      if (shaped) o.put(p.rot[k]);
      if (moving) o.put(p.motion[k]);
    }
  }
  comm.alltoall(out, in);
  Particles& q = w.p;
  for (int r = 0; r < R; ++r) {
    const std::vector<char>& b = in[static_cast<std::size_t>(r)];
    Cursor c{b.data(), b.data() + b.size()};
    for (std::size_t k = ghost_begin[static_cast<std::size_t>(r)]; k < ghost_begin[static_cast<std::size_t>(r) + 1]; ++k) {
      q.x[k] = c.get<Vec3>();
      q.v[k] = c.get<Vec3>();
      q.omega[k] = c.get<Vec3>();
      q.q.mut()[k] = c.get<Quat>();
      if (shaped) q.rot.mut()[k] = c.get<Mat3>();
      if (moving) {
        if (q.motion.size() != q.size()) q.motion.mut().assign(q.size(), 0.0);
        q.motion.mut()[k] = c.get<double>();
      }
    }
    if (!c.done()) throw std::logic_error("domain decomposition: a ghost message does not fit its ghosts");
  }
}

void Decomposition::rebuild(World& w) {
  Timer timer(seconds);
  const int me = rank(), R = ranks();
  Particles& p = w.p;
  const std::size_t n_old = p.size(), own_old = w.owned();
  const std::size_t nw = w.walls_.size();
  const GrainRows::Optional opt = GrainRows::optional(w);
  // Rebalance when the modelled cost has drifted (or at the first rebuild after a resume).
  if (++rebuilds_since_balance >= kBalanceEvery) {
    rebuilds_since_balance = 0;
    const std::vector<double> cost = grain_costs(w, own_old);
    const double mine = std::accumulate(cost.begin(), cost.end(), 0.0);
    double most = mine;
    comm.max(&most, 1);
    std::int64_t total = std::llround(mine * 2);  // costs are multiples of 1/2: exact in half-units
    comm.sum(&total, 1);
    const double mean = 0.5 * static_cast<double>(total) / R;
    if (mean > 0 && most > kImbalance * mean) {
      // Every rank's grains (position, cost, id) on every rank, in id order.
      std::vector<char> b;
      Bytes o{b};
      for (std::size_t k = 0; k < own_old; ++k) o.put(p.x[k]), o.put(cost[k]), o.put(p.id[k]);
      std::vector<std::vector<char>> all;
      comm.allgather(b, all);
      struct G {
        Vec3 x;
        double c;
        std::int64_t id;
      };
      std::vector<G> g;
      for (const auto& a : all) {
        Cursor c{a.data(), a.data() + a.size()};
        while (!c.done()) {
          G e;
          e.x = c.get<Vec3>();
          e.c = c.get<double>();
          e.id = c.get<std::int64_t>();
          g.push_back(e);
        }
      }
      std::sort(g.begin(), g.end(), [](const G& a, const G& b2) { return a.id < b2.id; });
      std::vector<Vec3> xs(g.size());
      std::vector<double> cs(g.size());
      std::vector<std::int64_t> ids(g.size());
      for (std::size_t k = 0; k < g.size(); ++k) xs[k] = g[k].x, cs[k] = g[k].c, ids[k] = g[k].id;
      partition(xs, cs, ids);
      ++balances;
    }
  }
  // 1. Migration: grains whose centre left this rank's box, with their walls' contact rows
  // and every pair of theirs (the new owner carries the pairs' state on).
  std::vector<std::vector<std::uint32_t>> pairs_of(own_old);
  for (std::size_t k = 0; k < w.pairs_.size(); ++k) {
    if (w.pairs_.i[k] < own_old) pairs_of[w.pairs_.i[k]].push_back(static_cast<std::uint32_t>(k));
    if (w.pairs_.j[k] < own_old) pairs_of[w.pairs_.j[k]].push_back(static_cast<std::uint32_t>(k));
  }
  out.assign(static_cast<std::size_t>(R), {});
  std::vector<std::uint32_t> keep;
  std::vector<std::int64_t> sent_count(static_cast<std::size_t>(R), 0);
  for (int r = 0; r < R; ++r) Bytes{out[static_cast<std::size_t>(r)]}.put(std::int64_t{0});
  for (std::size_t k = 0; k < own_old; ++k) {
    const int r = owner(p.x[k]);
    if (r == me) {
      keep.push_back(static_cast<std::uint32_t>(k));
      continue;
    }
    Bytes o{out[static_cast<std::size_t>(r)]};
    GrainRows::put_particle(o, p, k);
    GrainRows::put_plane(o, opt, w.plane_contacts_, nw, n_old, k);
    GrainRows::put_mesh(o, w.mesh_contacts_, n_old, k);
    o.put(static_cast<std::int64_t>(pairs_of[k].size()));
    for (std::uint32_t c : pairs_of[k])
      GrainRows::put_pair(o, opt, w.pairs_, c, p.id[w.pairs_.i[c]], p.id[w.pairs_.j[c]]);
    ++sent_count[static_cast<std::size_t>(r)];
    ++migrated;
    for (int a = 0; a < 3; ++a) {
      if (p.x[k][a] < box_lo[static_cast<std::size_t>(me)][a]) ++crossed[static_cast<std::size_t>(2 * a)];
      if (p.x[k][a] >= box_hi[static_cast<std::size_t>(me)][a]) ++crossed[static_cast<std::size_t>(2 * a + 1)];
    }
  }
  for (int r = 0; r < R; ++r) std::memcpy(out[static_cast<std::size_t>(r)].data(), &sent_count[static_cast<std::size_t>(r)], 8);
  comm.alltoall(out, in);
  std::size_t arrived = 0;
  for (int r = 0; r < R; ++r) {
    std::int64_t c = 0;
    std::memcpy(&c, in[static_cast<std::size_t>(r)].data(), 8);
    arrived += static_cast<std::size_t>(c);
  }
  // 2. This rank's grains: those kept, then those arrived; their state in new stores.
  const std::size_t own_new = keep.size() + arrived;
  Particles np;
  PlaneContacts pc;
  MeshContacts mc;
  GrainRows::make_stores(w, own_new, np, pc, mc);
  // The pool of pairs' state to carry on: this rank's old pairs and the arrived ones, by ids.
  PairStore pool;
  std::vector<std::uint64_t> pool_key;
  const bool fric = opt.pair_spring, cache = opt.cache, carry = opt.carry;
  std::size_t npool = w.pairs_.size();
  pool.resize(npool, fric, cache, carry);
  for (std::size_t k = 0; k < w.pairs_.size(); ++k) {
    pool.copy_state(k, w.pairs_, k);
    pool_key.push_back(id_key(p.id[w.pairs_.i[k]], p.id[w.pairs_.j[k]]));
  }
  for (std::size_t k = 0; k < keep.size(); ++k) {
    GrainRows::copy_particle(np, k, p, keep[k]);
    GrainRows::copy_plane(pc, own_new, k, w.plane_contacts_, n_old, keep[k], nw);
    GrainRows::copy_mesh(mc, own_new, k, w.mesh_contacts_, n_old, keep[k]);
  }
  {
    std::size_t k = keep.size();
    for (int r = 0; r < R; ++r) {
      const std::vector<char>& b = in[static_cast<std::size_t>(r)];
      Cursor c{b.data(), b.data() + b.size()};
      const auto count = c.get<std::int64_t>();
      for (std::int64_t g = 0; g < count; ++g, ++k) {
        GrainRows::get_particle(c, np, k);
        GrainRows::get_plane(c, opt, pc, nw, own_new, k);
        GrainRows::get_mesh(c, mc, own_new, k);
        const auto npairs = c.get<std::int64_t>();
        for (std::int64_t e = 0; e < npairs; ++e) {
          const auto a = c.get<std::int64_t>(), bb = c.get<std::int64_t>();
          pool.resize(npool + 1, fric, cache, carry);
          GrainRows::get_pair(c, opt, pool, npool);
          pool_key.push_back(id_key(a, bb));
          ++npool;
        }
      }
    }
  }
  // The spatial sort, on the serial schedule (the same counters as one rank's).
  bool sort_now = false;
  if (w.x_at_build_.size() == n_old && w.opt.sort_every > 0 && ++w.rebuilds_since_sort_ >= w.opt.sort_every) {
    w.rebuilds_since_sort_ = 0;
    sort_now = true;
    ++w.stats.sorts;
  }
  std::vector<std::uint32_t> order(own_new);
  std::iota(order.begin(), order.end(), 0u);
  if (sort_now && own_new > 1) {
    const std::vector<std::uint64_t> keys = w.spatial_keys(np.x.vector(), np.radius.vector(), own_new);
    std::stable_sort(order.begin(), order.end(), [&](std::uint32_t a, std::uint32_t b) { return keys[a] < keys[b]; });
  }
  // 3. Ghosts: this rank's grains near another rank's box, within what a pair there could
  // reach before the next rebuild (the largest radius anywhere + own radius + skin).
  double rmax = 0;
  for (std::size_t k = 0; k < own_new; ++k) rmax = std::max(rmax, np.radius[k]);
  comm.max(&rmax, 1);
  out.assign(static_cast<std::size_t>(R), {});
  send_rows.assign(static_cast<std::size_t>(R), {});
  for (std::size_t s = 0; s < own_new; ++s) {
    const std::uint32_t k = order[s];
    const double reach = rmax + np.radius[k] + w.skin_;
    for (int r = 0; r < R; ++r) {
      if (r == me || box_distance2(r, np.x[k]) >= reach * reach) continue;
      Bytes o{out[static_cast<std::size_t>(r)]};
      GrainRows::put_particle(o, np, k);
      send_rows[static_cast<std::size_t>(r)].push_back(static_cast<std::uint32_t>(s));
      ++ghost_rows_sent;
    }
  }
  comm.alltoall(out, in);
  std::size_t n_ghost = 0;
  {
    Particles probe;  // a row's size in bytes
    probe.resize(1);
    std::vector<char> b;
    Bytes o{b};
    GrainRows::put_particle(o, probe, 0);
    for (int r = 0; r < R; ++r) n_ghost += in[static_cast<std::size_t>(r)].size() / b.size();
  }
  // 4. The new rows: own grains in `order`, then the ghosts by sending rank.
  const std::size_t n_new = own_new + n_ghost;
  Particles fp;
  PlaneContacts fpc;
  MeshContacts fmc;
  GrainRows::make_stores(w, n_new, fp, fpc, fmc);
  for (std::size_t s = 0; s < own_new; ++s) {
    GrainRows::copy_particle(fp, s, np, order[s]);
    GrainRows::copy_plane(fpc, n_new, s, pc, own_new, order[s], nw);
    GrainRows::copy_mesh(fmc, n_new, s, mc, own_new, order[s]);
  }
  ghost_begin.assign(static_cast<std::size_t>(R) + 1, own_new);
  {
    std::size_t k = own_new;
    for (int r = 0; r < R; ++r) {
      ghost_begin[static_cast<std::size_t>(r)] = k;
      const std::vector<char>& b = in[static_cast<std::size_t>(r)];
      Cursor c{b.data(), b.data() + b.size()};
      while (!c.done()) GrainRows::get_particle(c, fp, k++);
    }
    ghost_begin[static_cast<std::size_t>(R)] = k;
  }
  w.p = std::move(fp);
  w.ghosts_ = n_ghost;
  w.plane_contacts_ = std::move(fpc);
  w.mesh_contacts_ = std::move(fmc);
  // 5. The neighbour list over the new rows, with the pool's state.
  std::vector<std::uint32_t> by_key(pool_key.size());
  std::iota(by_key.begin(), by_key.end(), 0u);
  std::sort(by_key.begin(), by_key.end(), [&](std::uint32_t a, std::uint32_t b) { return pool_key[a] < pool_key[b]; });
  w.build_pairs([&](std::int64_t a, std::int64_t b) -> std::ptrdiff_t {
    const std::uint64_t key = id_key(a, b);
    auto it = std::lower_bound(by_key.begin(), by_key.end(), key,
                               [&](std::uint32_t e, std::uint64_t v) { return pool_key[e] < v; });
    return it != by_key.end() && pool_key[*it] == key ? static_cast<std::ptrdiff_t>(*it) : -1;
  }, pool);
}

World Decomposition::gather(const World& w) const {
  // Every rank's own grains with their wall rows, x and radius at the last build, and the
  // pairs of which they are grain i, to rank 0.
  const int R = ranks();
  const std::size_t own = w.owned(), n = w.p.size(), nw = w.walls_.size();
  const GrainRows::Optional opt = GrainRows::optional(w);
  std::vector<std::vector<char>> to(static_cast<std::size_t>(R)), recv;  // all to rank 0
  {
    Bytes o{to[0]};
    o.put(static_cast<std::int64_t>(own));
    for (std::size_t k = 0; k < own; ++k) {
      GrainRows::put_particle(o, w.p, k);
      GrainRows::put_plane(o, opt, w.plane_contacts_, nw, n, k);
      GrainRows::put_mesh(o, w.mesh_contacts_, n, k);
      o.put(k < w.x_at_build_.size() ? w.x_at_build_[k] : Vec3(Vec3::Zero()));
      o.put(k < w.radius_at_build_.size() ? w.radius_at_build_[k] : 0.0);
    }
    std::int64_t np = 0;
    for (std::size_t k = 0; k < w.pairs_.size(); ++k) np += w.pairs_.i[k] < own;
    o.put(np);
    for (std::size_t k = 0; k < w.pairs_.size(); ++k)
      if (w.pairs_.i[k] < own) GrainRows::put_pair(o, opt, w.pairs_, k, w.p.id[w.pairs_.i[k]], w.p.id[w.pairs_.j[k]]);
    // The counters each rank keeps of its own grains and pairs.
    o.put(w.stats);
    o.put(w.carry);
  }
  comm.alltoall(to, recv);
  World g;
  if (rank() != 0) return g;
  g.materials = w.materials;
  g.law = w.law;
  g.box = w.box;
  g.domain_lo = w.domain_lo;
  g.domain_hi = w.domain_hi;
  g.opt = w.opt;
  g.time = w.time;
  g.step_count = w.step_count;
  g.shapes_ = w.shapes_;
  g.walls_ = w.walls_;
  g.skin_ = w.skin_;
  g.all_spheres_ = w.all_spheres_;
  g.rebuilds_since_sort_ = w.rebuilds_since_sort_;
  g.wall_at_build_ = w.wall_at_build_;
  std::size_t total = 0;
  for (const auto& b : recv) {
    std::int64_t c = 0;
    std::memcpy(&c, b.data(), 8);
    total += static_cast<std::size_t>(c);
  }
  Particles all;
  PlaneContacts pc;
  MeshContacts mc;
  GrainRows::make_stores(w, total, all, pc, mc);
  std::vector<Vec3> xb(total);
  std::vector<double> rb(total);
  PairStore pairs;
  const bool fric = opt.pair_spring, cache = opt.cache, carry = opt.carry;
  std::vector<std::pair<std::int64_t, std::int64_t>> pair_ids;
  StepStats stats{};
  CarryStats cs{};
  std::size_t k = 0, npairs = 0;
  for (const auto& b : recv) {
    Cursor c{b.data(), b.data() + b.size()};
    const auto count = c.get<std::int64_t>();
    for (std::int64_t e = 0; e < count; ++e, ++k) {
      GrainRows::get_particle(c, all, k);
      GrainRows::get_plane(c, opt, pc, nw, total, k);
      GrainRows::get_mesh(c, mc, total, k);
      xb[k] = c.get<Vec3>();
      rb[k] = c.get<double>();
    }
    const auto np = c.get<std::int64_t>();
    for (std::int64_t e = 0; e < np; ++e) {
      const auto a = c.get<std::int64_t>(), bb = c.get<std::int64_t>();
      pairs.resize(npairs + 1, fric, cache, carry);
      GrainRows::get_pair(c, opt, pairs, npairs++);
      pair_ids.emplace_back(a, bb);
    }
    const StepStats s = c.get<StepStats>();
    const CarryStats cr = c.get<CarryStats>();
    // Counts add up (each pair and grain is counted by one rank); the rest is global.
    stats.touching_pairs += s.touching_pairs, stats.wall_contacts += s.wall_contacts;
    stats.narrow_calls += s.narrow_calls, stats.support_calls += s.support_calls;
    stats.reused_supports += s.reused_supports, stats.total_narrow_calls += s.total_narrow_calls;
    stats.total_support_calls += s.total_support_calls, stats.total_touching += s.total_touching;
    stats.total_reused += s.total_reused;
    stats.rebuilds = s.rebuilds, stats.sorts = s.sorts, stats.steps = s.steps;
    cs.carried += cr.carried, cs.checks += cr.checks, cs.over += cr.over, cs.apart += cr.apart;
    cs.max_angle = std::max(cs.max_angle, cr.max_angle);
    cs.max_depth_error = std::max(cs.max_depth_error, cr.max_depth_error);
    cs.max_depth_abs_error = std::max(cs.max_depth_abs_error, cr.max_depth_abs_error);
    cs.depth_sum += cr.depth_sum;
  }
  g.stats = stats;
  g.carry = cs;
  // In id order: the same whole world whatever the number of ranks.
  std::vector<std::uint32_t> perm(total);
  std::iota(perm.begin(), perm.end(), 0u);
  std::sort(perm.begin(), perm.end(), [&](std::uint32_t a, std::uint32_t b) { return all.id[a] < all.id[b]; });
  GrainRows::make_stores(w, total, g.p, g.plane_contacts_, g.mesh_contacts_);
  g.x_at_build_.resize(total);
  g.radius_at_build_.resize(total);
  std::vector<std::uint32_t> index_of_id;  // id -> row
  std::int64_t max_id = -1;
  for (std::size_t e = 0; e < total; ++e) max_id = std::max(max_id, all.id[e]);
  index_of_id.assign(static_cast<std::size_t>(max_id + 1), UINT32_MAX);
  for (std::size_t e = 0; e < total; ++e) {
    const std::uint32_t f = perm[e];
    GrainRows::copy_particle(g.p, e, all, f);
    GrainRows::copy_plane(g.plane_contacts_, total, e, pc, total, f, nw);
    GrainRows::copy_mesh(g.mesh_contacts_, total, e, mc, total, f);
    g.x_at_build_[e] = xb[f];
    g.radius_at_build_[e] = rb[f];
    index_of_id[static_cast<std::size_t>(all.id[f])] = static_cast<std::uint32_t>(e);
  }
  // Pairs by (i, j) rows: the slot order of a world whose rows are in id order.
  std::vector<std::uint32_t> po(npairs);
  std::iota(po.begin(), po.end(), 0u);
  std::sort(po.begin(), po.end(), [&](std::uint32_t a, std::uint32_t b) { return pair_ids[a] < pair_ids[b]; });
  g.pairs_.resize(npairs, fric, cache, carry);
  for (std::size_t e = 0; e < npairs; ++e) {
    const std::uint32_t f = po[e];
    g.pairs_.i[e] = index_of_id[static_cast<std::size_t>(pair_ids[f].first)];
    g.pairs_.j[e] = index_of_id[static_cast<std::size_t>(pair_ids[f].second)];
    g.pairs_.copy_state(e, pairs, f);
  }
  g.index_pairs();
  return g;
}

}  // namespace grains::dem

namespace grains::dem {

void World::distribute(Comm& c) {
  if (c.size() <= 1) return;
  comm_ = &c;
  dd_ = std::make_shared<Decomposition>(c);
  dd_->distribute(*this);
}

World World::gathered() const {
  if (dd_) return dd_->gather(*this);
  // One rank: the same canonical world (rows in id order) as a decomposed run's.
  World copy = *this;
  std::vector<std::uint32_t> perm(p.size());
  std::iota(perm.begin(), perm.end(), 0u);
  std::sort(perm.begin(), perm.end(), [&](std::uint32_t a, std::uint32_t b) { return p.id[a] < p.id[b]; });
  copy.keep_rows(perm, perm.size());
  return copy;
}

World::DomainShare World::domain_share() const {
  DomainShare s;
  s.grains = static_cast<std::int64_t>(owned());
  s.ghosts = static_cast<std::int64_t>(ghosts_);
  if (dd_) {
    s.migrated = dd_->migrated;
    s.ghost_rows_sent = dd_->ghost_rows_sent;
    s.balances = dd_->balances;
    s.exchange_seconds = dd_->seconds;
    s.box_lo = dd_->box_lo[static_cast<std::size_t>(dd_->rank())];
    s.box_hi = dd_->box_hi[static_cast<std::size_t>(dd_->rank())];
    s.crossed = dd_->crossed;
  }
  return s;
}

void World::keep_rows(const std::vector<std::uint32_t>& rows, std::size_t n_own) {
  const std::size_t n_old = p.size(), n = rows.size(), nw = walls_.size();
  Particles np;
  PlaneContacts pc;
  MeshContacts mc;
  GrainRows::make_stores(*this, n, np, pc, mc);
  std::vector<Vec3> xb(n);
  std::vector<double> rb(n);
  std::vector<std::uint32_t> local(n_old, UINT32_MAX);
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint32_t f = rows[k];
    local[f] = static_cast<std::uint32_t>(k);
    GrainRows::copy_particle(np, k, p, f);
    GrainRows::copy_plane(pc, n, k, plane_contacts_, n_old, f, nw);
    GrainRows::copy_mesh(mc, n, k, mesh_contacts_, n_old, f);
    if (f < x_at_build_.size()) xb[k] = x_at_build_[f];
    if (f < radius_at_build_.size()) rb[k] = radius_at_build_[f];
  }
  // The pairs with a grain of this rank's (both grains are here: the other is a ghost).
  std::vector<std::uint32_t> kept;
  for (std::size_t k = 0; k < pairs_.size(); ++k) {
    const std::uint32_t a = local[pairs_.i[k]], b = local[pairs_.j[k]];
    if ((a < n_own || b < n_own) && a != UINT32_MAX && b != UINT32_MAX) kept.push_back(static_cast<std::uint32_t>(k));
  }
  auto slot = [&](std::uint32_t k) {
    const std::uint32_t a = local[pairs_.i[k]], b = local[pairs_.j[k]];
    return a < b ? (static_cast<std::uint64_t>(a) << 32 | b) : (static_cast<std::uint64_t>(b) << 32 | a);
  };
  std::sort(kept.begin(), kept.end(), [&](std::uint32_t a, std::uint32_t b) { return slot(a) < slot(b); });
  PairStore ps;
  {
    const GrainRows::Optional f = GrainRows::optional(*this);
    ps.resize(kept.size(), f.pair_spring, f.cache, f.carry);
  }
  for (std::size_t e = 0; e < kept.size(); ++e) {
    ps.i[e] = local[pairs_.i[kept[e]]];
    ps.j[e] = local[pairs_.j[kept[e]]];
    ps.copy_state(e, pairs_, kept[e]);
  }
  p = std::move(np);
  plane_contacts_ = std::move(pc);
  mesh_contacts_ = std::move(mc);
  pairs_ = std::move(ps);
  ghosts_ = n - n_own;
  const bool built = x_at_build_.size() == n_old;
  x_at_build_ = built ? std::move(xb) : std::vector<Vec3>{};
  radius_at_build_ = built ? std::move(rb) : std::vector<double>{};
  index_pairs();
}

template <class Lookup>
void World::build_pairs(Lookup lookup, const PairStore& pool) {
  std::vector<std::uint32_t> ni, nj;
  ni.reserve(pairs_.size() + 16);
  nj.reserve(pairs_.size() + 16);
  if (opt.broad_phase == BroadPhaseKind::Grid) build_grid_pairs(ni, nj);
  else build_sap_pairs(ni, nj);
  // Pairs with a grain of this rank's only (ghost-ghost pairs are another rank's).
  const std::uint32_t own = static_cast<std::uint32_t>(owned());
  std::size_t m = 0;
  for (std::size_t k = 0; k < ni.size(); ++k)
    if (ni[k] < own || nj[k] < own) ni[m] = ni[k], nj[m] = nj[k], ++m;
  ni.resize(m);
  nj.resize(m);
  PairStore next;
  next.resize(m, materials.any_friction, uses_support_cache(), uses_carry());
  next.i = std::move(ni);
  next.j = std::move(nj);
  for (std::size_t k = 0; k < m; ++k) {
    if (p.id[next.i[k]] > p.id[next.j[k]]) std::swap(next.i[k], next.j[k]);
    const std::ptrdiff_t e = lookup(p.id[next.i[k]], p.id[next.j[k]]);
    if (e >= 0) next.copy_state(k, pool, static_cast<std::size_t>(e));
  }
  pairs_ = std::move(next);
  index_pairs();
  x_at_build_ = p.x.vector();
  radius_at_build_ = p.radius.vector();
  ++stats.rebuilds;
}

}  // namespace grains::dem
