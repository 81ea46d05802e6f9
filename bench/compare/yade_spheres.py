# The sphere comparison scene (bench/compare.md) in YADE: 1000 Hertz-Mindlin spheres,
# radius 1 mm, density 2500 kg/m^3, E = 5e7 Pa, nu = 0.3, restitution 0.3, friction 0.5,
# in a 20 x 20 x 60 mm box, dt = 1e-5 s, gravity, no numerical damping.
# With PACKING=settled_spheres_1000.csv (x,y,z,radius per line after a header; written by
# run.sh from LIGGGHTS's settled state) it starts from that packing and first runs SETTLE
# (default 5000) untimed steps so that contacts and their tangential springs exist again;
# without it, it places spheres at random and settles them (SETTLE default 40000).
# Then it times STEPS steps and prints wall and CPU time.
# Run: yade -j1 -n -x yade_spheres.py   (env STEPS, SETTLE, PACKING)
import math, os, time
from yade import pack, utils
from yade.wrapper import *

packing = os.environ.get('PACKING', '')
steps = int(os.environ.get('STEPS', '20000'))
settle = int(os.environ.get('SETTLE', '5000' if packing else '40000'))
mat = O.materials.append(FrictMat(young=5e7, poisson=0.3, density=2500, frictionAngle=math.atan(0.5)))
# Six boxes whose inner faces are the box x, y in [0, 0.02], z in [0, 0.06].
O.bodies.append(utils.aabbWalls([(0, 0, 0), (0.02, 0.02, 0.06)], thickness=0.002, material=mat))
if packing:
    with open(packing) as f:
        next(f)
        for line in f:
            x, y, z, r = (float(v) for v in line.split(',')[:4])
            O.bodies.append(utils.sphere((x, y, z), r, material=mat))
else:
    sp = pack.SpherePack()
    sp.makeCloud((0.001, 0.001, 0.001), (0.019, 0.019, 0.059), rMean=0.001, rRelFuzz=0, num=1000, seed=1)
    sp.toSimulation(material=mat)
nsph = sum(1 for b in O.bodies if isinstance(b.shape, Sphere))
O.engines = [
    ForceResetter(),
    InsertionSortCollider([Bo1_Sphere_Aabb(), Bo1_Box_Aabb()]),
    InteractionLoop([Ig2_Sphere_Sphere_ScGeom(), Ig2_Box_Sphere_ScGeom()],
                    [Ip2_FrictMat_FrictMat_MindlinPhys(en=0.3, es=0.3)],
                    [Law2_ScGeom_MindlinPhys_Mindlin()]),
    NewtonIntegrator(gravity=(0, 0, -9.81), damping=0.0),
]
O.dt = 1e-5
O.run(settle, True)
ke = utils.kineticEnergy()
t0, c0 = time.time(), time.process_time()
O.run(steps, True)
wall, cpu = time.time() - t0, time.process_time() - c0
nc = sum(1 for i in O.interactions if i.isReal)
print('RESULT yade spheres particles=%d steps=%d wall_s=%.3f cpu_s=%.3f wall_rate=%.4g cpu_rate=%.4g ke_J=%.3g contacts=%d threads=%d'
      % (nsph, steps, wall, cpu, nsph * steps / wall, nsph * steps / cpu, ke, nc, O.numThreads))
