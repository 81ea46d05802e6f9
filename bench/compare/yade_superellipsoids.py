# The non-spherical comparison scene (bench/compare.md) in YADE, whose Debian build has no
# superquadric shape but has LS-DEM (level-set bodies, Duriez & Bonelli 2021), which offers
# superellipsoids: N (default 250: LS-DEM is slow to settle) superellipsoids with semi-axes 0.5 : 0.75 : 1.0 mm and both exponents
# 0.5 (LIGGGHTS "blockiness" 4, grains e1 = e2 = 0.5), density 2500, friction 0.5, settled
# under gravity in the 20 x 20 x 60 mm box, dt = 1e-5 s; then STEPS timed steps.
# LS-DEM pairs with a linear contact law (FrictPhys, kn from E*r), not Hertz: YADE's
# Hertz-Mindlin law needs sphere radii.
# Run: yade -j1 -n -x yade_superellipsoids.py   (env N, STEPS, SETTLE, SPACING, NODES)
import math, os, random, time
from yade import utils
from yade.wrapper import *

n = int(os.environ.get('N', '250'))
steps = int(os.environ.get('STEPS', '1000'))
settle = int(os.environ.get('SETTLE', '15000'))
spacing = float(os.environ.get('SPACING', '0.0001'))   # level-set grid step, m
nodes = int(os.environ.get('NODES', '400'))            # boundary nodes per body
ext = (0.0005, 0.00075, 0.001)
mat = O.materials.append(FrictMat(young=5e7, poisson=0.3, density=2500, frictionAngle=math.atan(0.5)))
for axis, pos in ((0, 0), (0, 0.02), (1, 0), (1, 0.02), (2, 0), (2, 0.06)):
    O.bodies.append(utils.wall(pos, axis=axis, material=mat))
# One level-set shape for all bodies: building a distance field (fast marching) per body
# would dominate the setup, and the timed loop does not care.
t0 = time.time()
proto = utils.levelSetBody('superellipsoid', center=(0, 0, 0), extents=ext, epsilons=(0.5, 0.5),
                           spacing=spacing, nSurfNodes=nodes, material=mat)
setup_s = time.time() - t0
# A loose cubic lattice in the box, random orientations (seeded).
random.seed(1)
pitch = 0.0022
placed = 0
k = 0
while placed < n:
    i, j, l = k % 8, (k // 8) % 8, k // 64
    k += 1
    c = (0.0022 + i * pitch, 0.0022 + j * pitch, 0.0022 + l * pitch)
    b = Body()
    b.shape = proto.shape
    b.material = O.materials[mat]
    b.state.mass = proto.state.mass
    b.state.inertia = proto.state.inertia
    b.state.pos = c
    q = [random.gauss(0, 1) for _ in range(4)]
    nq = math.sqrt(sum(v * v for v in q))
    b.state.ori = Quaternion(q[0] / nq, q[1] / nq, q[2] / nq, q[3] / nq)
    b.state.blockedDOFs = ''
    O.bodies.append(b)
    placed += 1
O.engines = [
    ForceResetter(),
    InsertionSortCollider([Bo1_LevelSet_Aabb(), Bo1_Wall_Aabb()], verletDist=0.0002),
    InteractionLoop([Ig2_LevelSet_LevelSet_ScGeom(), Ig2_Wall_LevelSet_ScGeom()],
                    [Ip2_FrictMat_FrictMat_FrictPhys()],
                    [Law2_ScGeom_FrictPhys_CundallStrack()]),
    NewtonIntegrator(gravity=(0, 0, -9.81), damping=0.3),
]
O.dt = 1e-5
O.run(settle, True)
ke = utils.kineticEnergy()
t0, c0 = time.time(), time.process_time()
O.run(steps, True)
wall, cpu = time.time() - t0, time.process_time() - c0
nc = sum(1 for i in O.interactions if i.isReal)
print('RESULT yade superellipsoids particles=%d steps=%d wall_s=%.3f cpu_s=%.3f wall_rate=%.4g cpu_rate=%.4g ke_J=%.3g contacts=%d threads=%d shape_setup_s=%.2f nodes=%d'
      % (n, steps, wall, cpu, n * steps / wall, n * steps / cpu, ke, nc, O.numThreads, setup_s, nodes))
