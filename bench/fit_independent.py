#!/usr/bin/python3
"""An independent 14-parameter poly-superellipsoid fit and true-distance measure (bench/fit.md).

Nothing of libshape is used: own scan readers, own F, own residuals (scipy least_squares,
finite-difference Jacobian), own multistart, and the true distance from a dense sampling of
the posed surface (two parametrisations, kd-tree nearest sample, then a local pattern search
on the surface: a real surface point for every scan point, so an upper bound on the true
distance). It answers "what optimum exists" for `grains fit` to be compared with.

Usage: /usr/bin/python3 bench/fit_independent.py [SCAN ...] [--residual ray|grad|exact]
       [--starts N] [--e-max 1.9] [--json OUT]
Without SCAN: every scan in ../shared/data/scans.
"""
import argparse
import glob
import json
import os
import struct
import sys
import time

import numpy as np

try:
    from scipy.optimize import least_squares
    from scipy.spatial import ConvexHull, cKDTree
    from scipy.spatial.transform import Rotation
except ImportError as e:  # a bench-only dependency: `make deps` does not install it
    sys.exit(f"fit_independent.py: needs SciPy ({e}); on Debian 12: apt-get install python3-scipy")

HERE = os.path.dirname(os.path.abspath(__file__))
SCANS = os.path.join(os.environ.get("SHARED", os.path.join(HERE, "..", "..", "shared")), "data", "scans")

# ---------------------------------------------------------------- readers


def read_ply(path):
    with open(path, "rb") as f:
        header = []
        while True:
            line = f.readline().decode("ascii", "replace").strip()
            header.append(line)
            if line == "end_header":
                break
        body = f.read()
    fmt = [h.split()[1] for h in header if h.startswith("format")][0]
    elements = []
    for h in header:
        t = h.split()
        if t and t[0] == "element":
            elements.append([t[1], int(t[2]), []])
        elif t and t[0] == "property":
            elements[-1][2].append(t[1:])
    tmap = {"char": "b", "uchar": "B", "short": "h", "ushort": "H", "int": "i", "uint": "I",
            "float": "f", "double": "d", "int8": "b", "uint8": "B", "int16": "h", "uint16": "H",
            "int32": "i", "uint32": "I", "float32": "f", "float64": "d"}
    verts, faces = None, []
    if fmt == "ascii":
        tokens = body.decode("ascii").split()
        k = 0
        for name, n, props in elements:
            if name == "vertex":
                rows = []
                for _ in range(n):
                    row = []
                    for p in props:
                        if p[0] == "list":
                            c = int(tokens[k]); k += 1
                            row.append(tokens[k:k + c]); k += c
                        else:
                            row.append(float(tokens[k])); k += 1
                    rows.append(row)
                names = [p[-1] for p in props]
                verts = np.array([[r[names.index(a)] for a in "xyz"] for r in rows], float)
            else:
                for _ in range(n):
                    for p in props:
                        if p[0] == "list":
                            c = int(tokens[k]); k += 1
                            if name == "face":
                                faces.append([int(v) for v in tokens[k:k + c]])
                            k += c
                        else:
                            k += 1
    else:
        end = "<" if "little" in fmt else ">"
        off = 0
        for name, n, props in elements:
            if all(p[0] != "list" for p in props):
                dt = np.dtype([(p[-1], end + tmap[p[0]]) for p in props])
                arr = np.frombuffer(body, dt, n, off)
                off += n * dt.itemsize
                if name == "vertex":
                    verts = np.stack([arr[a].astype(float) for a in "xyz"], 1)
            else:
                for _ in range(n):
                    row = None
                    for p in props:
                        if p[0] == "list":
                            cs = struct.calcsize(end + tmap[p[1]])
                            c = struct.unpack_from(end + tmap[p[1]], body, off)[0]; off += cs
                            vs = struct.calcsize(end + tmap[p[2]])
                            row = list(struct.unpack_from(end + str(c) + tmap[p[2]], body, off)); off += c * vs
                        else:
                            off += struct.calcsize(end + tmap[p[0]])
                    if name == "face":
                        faces.append(row)
    tris = []
    for fc in faces:
        for i in range(1, len(fc) - 1):
            tris.append([fc[0], fc[i], fc[i + 1]])
    return verts, np.array(tris, int).reshape(-1, 3)


def read_stl(path):
    with open(path, "rb") as f:
        data = f.read()
    n = struct.unpack_from("<I", data, 80)[0] if len(data) >= 84 else -1
    if len(data) == 84 + 50 * n:
        arr = np.frombuffer(data, np.dtype([("n", "<3f4"), ("v", "<9f4"), ("a", "<u2")]), n, 84)
        corners = arr["v"].reshape(-1, 3).astype(float)
    else:
        corners = np.array([[float(x) for x in l.split()[1:4]] for l in data.decode("ascii").splitlines()
                            if l.strip().startswith("vertex")])
    uniq, inv = np.unique(corners, axis=0, return_inverse=True)
    return uniq, inv.reshape(-1, 3)


def read_scan(path):
    """Points the faces use (exact duplicates welded), centred; mesh volume if closed."""
    if path.lower().endswith(".ply"):
        v, t = read_ply(path)
    else:
        v, t = read_stl(path)
    if len(t) == 0:
        p = v - v.mean(0)
        return p, None
    uniq, inv = np.unique(v, axis=0, return_inverse=True)
    t = inv.reshape(-1)[t]
    used = np.unique(t)
    remap = -np.ones(len(uniq), int)
    remap[used] = np.arange(len(used))
    p = uniq[used]
    t = remap[t]
    off = p.mean(0)
    p = p - off
    # closed: every edge used by exactly two faces
    e = np.sort(np.concatenate([t[:, [0, 1]], t[:, [1, 2]], t[:, [2, 0]]]), 1)
    _, counts = np.unique(e, axis=0, return_counts=True)
    closed = bool(np.all(counts == 2))
    vol = None
    if closed:
        a, b, c = p[t[:, 0]], p[t[:, 1]], p[t[:, 2]]
        vol = abs(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6.0)
    return p, vol


# ---------------------------------------------------------------- the shape


def radii_of(s, l):
    rx = np.where(l[:, 0] >= 0, s[0], s[1])
    ry = np.where(l[:, 1] >= 0, s[2], s[3])
    rz = np.where(l[:, 2] >= 0, s[4], s[5])
    return rx, ry, rz


def F_and_grad(s, l):
    """F(l) and grad F(l) for points l (shape frame), plain powers (l of order one)."""
    e1, e2 = s[6], s[7]
    rx, ry, rz = radii_of(s, l)
    ax, ay, az = np.abs(l[:, 0]) / rx, np.abs(l[:, 1]) / ry, np.abs(l[:, 2]) / rz
    A = ax ** (2 / e1) + ay ** (2 / e1)
    F = A ** (e1 / e2) + az ** (2 / e2)
    with np.errstate(divide="ignore", invalid="ignore"):
        Ac = np.where(A > 0, A ** (e1 / e2 - 1), 0.0)
        gx = (2 / e2) * Ac * ax ** (2 / e1 - 1) / rx * np.sign(l[:, 0])
        gy = (2 / e2) * Ac * ay ** (2 / e1 - 1) / ry * np.sign(l[:, 1])
        gz = (2 / e2) * az ** (2 / e2 - 1) / rz * np.sign(l[:, 2])
    return F, np.stack([gx, gy, gz], 1)


def surface_on_rays(s, u):
    F, _ = F_and_grad(s, u)
    return (F ** (-s[7] / 2))[:, None] * u


def pose(x):
    """x = shape(8), centre(3), rotation vector(3) composed onto R0."""
    return x[:8], x[8:11], x[11:14]


def to_shape_frame(x, R0, p):
    s, c, w = pose(x)
    R = R0 @ Rotation.from_rotvec(w).as_matrix()
    return (p - c) @ R  # rows: R^T (p - c)


def residual(x, R0, p, kind):
    s = x[:8]
    l = to_shape_frame(x, R0, p)
    n = np.linalg.norm(l, axis=1)
    u = l / np.maximum(n, 1e-300)[:, None]
    Fu, gu = F_and_grad(s, u)
    ds = Fu ** (-s[7] / 2)
    if kind == "radial":
        return n - ds
    if kind == "ray":  # distance to the tangent plane at the ray's surface point
        cos = np.einsum("ij,ij->i", gu, u) / np.linalg.norm(gu, axis=1)
        return (n - ds) * cos
    if kind == "grad":  # F's value over its gradient norm, at the point itself
        F, g = F_and_grad(s, l)
        return (F - 1) / np.linalg.norm(g, axis=1)
    if kind == "gradG":  # G = F^(e2/2) (homogeneous of degree 1): value over gradient norm
        F, g = F_and_grad(s, l)
        G = F ** (s[7] / 2)
        gG = (s[7] / 2) * F[:, None] ** (s[7] / 2 - 1) * g
        return (G - 1) / np.linalg.norm(gG, axis=1)
    raise ValueError(kind)


# ---------------------------------------------------------------- true distance


def cube_dirs(n):
    a = -1 + (2 * np.arange(n) + 1.0) / n
    A, B = np.meshgrid(a, a, indexing="ij")
    A, B = A.ravel(), B.ravel()
    out = []
    for face in range(6):
        ax = face // 2
        v = np.empty((len(A), 3))
        v[:, ax] = -1.0 if face % 2 else 1.0
        v[:, (ax + 1) % 3] = np.tan(A * np.pi / 4)
        v[:, (ax + 2) % 3] = np.tan(B * np.pi / 4)
        out.append(v)
    v = np.concatenate(out)
    return v / np.linalg.norm(v, axis=1)[:, None]


def angle_surface(s, eta, om):
    """The angle parametrisation: dense where the radial chart is sparse (rims, edges)."""
    e1, e2 = s[6], s[7]
    ce, se, co, so = np.cos(eta), np.sin(eta), np.cos(om), np.sin(om)
    sp = lambda v, e: np.sign(v) * np.abs(v) ** e
    x, y, z = sp(ce, e2) * sp(co, e1), sp(ce, e2) * sp(so, e1), sp(se, e2)
    x = x * np.where(x >= 0, s[0], s[1])
    y = y * np.where(y >= 0, s[2], s[3])
    z = z * np.where(z >= 0, s[4], s[5])
    return np.stack([x, y, z], -1)


class TrueDistance:
    """Distances from points (shape frame) to the surface of shape s: nearest of a dense
    sampling, then a pattern search on the surface in the angle chart and the radial chart."""

    def __init__(self, s, n=300):
        self.s = np.asarray(s, float)
        u = cube_dirs(n)
        X1 = surface_on_rays(self.s, u)
        m = 4 * n
        eta = np.linspace(-np.pi / 2, np.pi / 2, m // 2 + 1)
        om = np.linspace(-np.pi, np.pi, m, endpoint=False)
        E, O = np.meshgrid(eta, om, indexing="ij")
        X2 = angle_surface(self.s, E.ravel(), O.ravel())
        self.X = np.concatenate([X1, X2])
        self.kind = np.concatenate([np.zeros(len(X1), int), np.ones(len(X2), int)])
        self.par = np.concatenate([np.stack([u[:, 0], u[:, 1], u[:, 2]], 1),
                                   np.stack([E.ravel(), O.ravel(), np.zeros(E.size)], 1)])
        self.tree = cKDTree(self.X)
        self.h_ang = np.pi / m

    def __call__(self, q, k=4, foot=False):
        d, idx = self.tree.query(q, k)
        best = d[:, 0].copy()
        X = self.X[idx[:, 0]].copy()
        for j in range(k):
            i = idx[:, j]
            # zoom in the chart of that sample
            for kind, zoom in ((1, lambda qq, ii: self._zoom_angle(qq, self.par[ii, 0], self.par[ii, 1])),
                               (0, lambda qq, ii: self._zoom_ray(qq, self.par[ii]))):
                sel = np.nonzero(self.kind[i] == kind)[0]
                if len(sel):
                    dz, Xz = zoom(q[sel], i[sel])
                    better = dz < best[sel]
                    best[sel[better]] = dz[better]
                    X[sel[better]] = Xz[better]
        return (best, X) if foot else best

    def _zoom_angle(self, q, eta, om):
        step = 2 * self.h_ang
        g = np.arange(-3, 4) / 3.0
        dE, dO = np.meshgrid(g, g, indexing="ij")
        dE, dO = dE.ravel(), dO.ravel()
        bx = angle_surface(self.s, eta, om)
        best = np.linalg.norm(bx - q, axis=1)
        for _ in range(14):
            E = np.clip(eta[:, None] + step * dE[None, :], -np.pi / 2, np.pi / 2)
            O = om[:, None] + step * dO[None, :]
            X = angle_surface(self.s, E, O)
            d = np.linalg.norm(X - q[:, None, :], axis=2)
            j = np.argmin(d, 1)
            r = np.arange(len(q))
            better = d[r, j] < best
            best = np.where(better, d[r, j], best)
            eta = np.where(better, E[r, j], eta)
            om = np.where(better, O[r, j], om)
            bx = np.where(better[:, None], X[r, j], bx)
            step *= 0.5
        return best, bx

    def _zoom_ray(self, q, u):
        a = np.where(np.abs(u[:, :1]) < 0.6, np.array([[1.0, 0, 0]]), np.array([[0, 1.0, 0]]))
        t1 = np.cross(u, a); t1 /= np.linalg.norm(t1, axis=1)[:, None]
        t2 = np.cross(u, t1)
        g = np.arange(-3, 4) / 3.0
        A, B = np.meshgrid(g, g, indexing="ij")
        A, B = A.ravel(), B.ravel()
        step = 4.0 / 300
        bx = surface_on_rays(self.s, u)
        best = np.linalg.norm(bx - q, axis=1)
        for _ in range(14):
            V = u[:, None, :] + step * (A[None, :, None] * t1[:, None, :] + B[None, :, None] * t2[:, None, :])
            V /= np.linalg.norm(V, axis=2)[:, :, None]
            X = surface_on_rays(self.s, V.reshape(-1, 3)).reshape(V.shape)
            d = np.linalg.norm(X - q[:, None, :], axis=2)
            j = np.argmin(d, 1)
            r = np.arange(len(q))
            better = d[r, j] < best
            best = np.where(better, d[r, j], best)
            u = np.where(better[:, None], V[r, j], u)
            bx = np.where(better[:, None], X[r, j], bx)
            step *= 0.5
        return best, bx


def true_distances(x, R0, p, n=300):
    l = to_shape_frame(x, R0, p)
    return TrueDistance(x[:8], n)(l)


# ---------------------------------------------------------------- the fit


def volume(s):
    """Closed form: each octant is 1/8 of a superellipsoid with those radii."""
    from scipy.special import beta
    e1, e2 = s[6], s[7]
    v1 = 2 * e1 * e2 * beta(e1 / 2, e1 / 2) * beta(e2 / 2 + 1, e2)  # unit radii, full shape
    tot = 0
    for a in s[0:2]:
        for b in s[2:4]:
            for c in s[4:6]:
                tot += a * b * c
    return v1 * tot / 8


def starts(u, e_vals, n_random, rng):
    cov = u.T @ u / len(u)
    w, V = np.linalg.eigh(cov)
    V = V[:, ::-1]
    out = []
    for order in ([0, 1, 2], [1, 2, 0], [0, 2, 1]):
        R = V[:, order].copy()
        if np.linalg.det(R) < 0:
            R[:, 1] *= -1
        out.append(R)
    for _ in range(n_random):
        out.append(Rotation.random(random_state=rng).as_matrix())
    res = []
    for R in out:
        v = u @ R
        hi, lo = np.quantile(v, 0.995, 0), np.quantile(v, 0.005, 0)
        for e1 in e_vals:
            for e2 in e_vals:
                x = np.zeros(14)
                x[0:6:2] = np.maximum(hi, 0.05)
                x[1:6:2] = np.maximum(-lo, 0.05)
                x[6], x[7] = e1, e2
                res.append((R, x))
    return res


def fit(u, kind, e_min, e_max, n_starts_random, rng, screen_n=600, keep=6):
    lb = np.r_[np.full(6, 0.01), e_min, e_min, np.full(6, -np.inf)]
    ub = np.r_[np.full(6, 100.0), e_max, e_max, np.full(6, np.inf)]
    idx = np.linspace(0, len(u) - 1, min(len(u), screen_n)).astype(int)
    screen = u[idx]
    cands = []
    for R0, x0 in starts(u, (0.4, 1.0, 1.6), n_starts_random, rng):
        try:
            r = least_squares(residual, x0, bounds=(lb, ub), args=(R0, screen, kind), max_nfev=200,
                              x_scale="jac", ftol=1e-8, xtol=1e-8)
        except Exception:
            continue
        if np.isfinite(r.cost):
            cands.append((r.cost, R0, r.x))
    cands.sort(key=lambda c: c[0])
    out = []
    for cost, R0, x0 in cands[:keep]:
        r = least_squares(residual, x0, bounds=(lb, ub), args=(R0, u, kind), x_scale="jac",
                          ftol=1e-12, xtol=1e-12, gtol=1e-12, max_nfev=2000)
        out.append((2 * r.cost / len(u), R0, r.x))
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("scans", nargs="*")
    ap.add_argument("--residual", default="ray", choices=["ray", "grad", "gradG", "radial"])
    ap.add_argument("--random-starts", type=int, default=8)
    ap.add_argument("--e-min", type=float, default=0.1)
    ap.add_argument("--e-max", type=float, default=1.9)
    ap.add_argument("--max-points", type=int, default=3000)
    ap.add_argument("--keep", type=int, default=6)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--json")
    a = ap.parse_args()
    scans = a.scans or sorted(glob.glob(os.path.join(SCANS, "*", "*.p*")) + glob.glob(os.path.join(SCANS, "*", "*.stl")))
    rng = np.random.default_rng(a.seed)
    rows = []
    print("| scan | points | residual | e range | best true RMS % r_eq(scan) | max % | its objective rank | e1 e2 | time s |")
    print("|---|---|---|---|---|---|---|---|---|")
    for path in scans:
        t0 = time.time()
        p, vol = read_scan(path)
        if vol is None:
            vol = ConvexHull(p).volume
        scale = np.sqrt((p ** 2).sum(1).mean())
        u = p / scale
        r_eq = (3 * vol / (4 * np.pi)) ** (1 / 3)
        fit_u = u
        if a.max_points and len(u) > a.max_points:
            fit_u = u[(np.arange(a.max_points) * (len(u) / a.max_points)).astype(int)]
        sols = fit(fit_u, a.residual, a.e_min, a.e_max, a.random_starts, rng, keep=a.keep)
        best = None
        for rank, (cost, R0, x) in enumerate(sols):
            d = true_distances(x, R0, u) * scale
            rms, mx = np.sqrt((d ** 2).mean()), d.max()
            if best is None or rms < best[0]:
                best = (rms, mx, rank, cost, R0, x)
        rms, mx, rank, cost, R0, x = best
        name = os.path.basename(path)
        s = x[:8]
        row = dict(scan=name, points=len(u), residual=a.residual, rms_rel=rms / r_eq, max_rel=mx / r_eq,
                   rank=rank, cost=cost, shape=list(s[:6] * scale) + [s[6], s[7]],
                   fitted_volume=volume(s) * scale ** 3, scan_volume=vol, time_s=time.time() - t0,
                   R=(R0 @ Rotation.from_rotvec(x[11:14]).as_matrix()).tolist(), centre=list(x[8:11] * scale))
        rows.append(row)
        print(f"| {name} | {len(u)} | {a.residual} | [{a.e_min}, {a.e_max}] | {100 * rms / r_eq:.2f} | "
              f"{100 * mx / r_eq:.1f} | {rank} | {s[6]:.3f} {s[7]:.3f} | {time.time() - t0:.1f} |", flush=True)
    if a.json:
        with open(a.json, "w") as f:
            json.dump(rows, f, indent=1)


if __name__ == "__main__":
    main()
