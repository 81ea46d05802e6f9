#!/usr/bin/env python3
"""Writes drum_stl.stl: a closed drum (a 48-gon cylinder with flat end caps) of radius
0.15 m and length 0.08 m along x, centred at the origin, as ASCII STL (192 facets, closed:
every edge shared by two facets, so `[[particles]] inside = "drum"` accepts it).
Run from anywhere:  python3 data/scenes/make_drum_stl.py"""
import math
import os

R, L, N = 0.15, 0.08, 48


def main():
    ring = [(R * math.cos(2 * math.pi * k / N), R * math.sin(2 * math.pi * k / N)) for k in range(N)]
    x0, x1 = -L / 2, L / 2
    tris = []
    for k in range(N):
        (y0, z0), (y1, z1) = ring[k], ring[(k + 1) % N]
        a, b, c, d = (x0, y0, z0), (x0, y1, z1), (x1, y1, z1), (x1, y0, z0)
        tris += [(a, b, c), (a, c, d)]                # side (outward normals)
        tris.append(((x0, 0.0, 0.0), (x0, y1, z1), (x0, y0, z0)))  # cap at x0
        tris.append(((x1, 0.0, 0.0), (x1, y0, z0), (x1, y1, z1)))  # cap at x1
    f = lambda p: " ".join("%.9g" % v for v in p)
    out = ["solid drum"]
    for t in tris:
        u = [t[1][i] - t[0][i] for i in range(3)]
        v = [t[2][i] - t[0][i] for i in range(3)]
        n = (u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0])
        s = math.sqrt(sum(x * x for x in n))
        out += ["  facet normal " + f([x / s for x in n]), "    outer loop"]
        out += ["      vertex " + f(p) for p in t]
        out += ["    endloop", "  endfacet"]
    out.append("endsolid drum")
    path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "drum_stl.stl")
    with open(path + ".tmp", "w") as o:
        o.write("\n".join(out) + "\n")
    os.replace(path + ".tmp", path)
    print("wrote", path, len(tris), "facets")


if __name__ == "__main__":
    main()
