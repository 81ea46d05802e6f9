#!/usr/bin/env bash
# Writes the shipped triaxial scenes data/scenes/triaxial_<group>[_reduced].toml (seed
# section 6.2, Table 2) from one template, so that the four shape groups differ only in
# their shape line and consolidation friction. Run from the repository root:
#   bash bench/triaxial/make_scenes.sh
# tests/triaxial reads data/scenes/triaxial_spheres_reduced.toml itself (with a few
# `--set`-style overrides: 300 grains, shorter shearing), so a change here is tested there.
set -euo pipefail
cd "$(dirname "$0")/../.."
# Ottawa 20-30 (the seed's Fig. 23): equivalent diameters sampled from the shipped sieve
# curve by mass, between the #30 (0.60 mm) and #20 (0.85 mm) sieves; path relative to the scene.
D='sieve = "../gsd/ottawa_20_30.csv", by_mass = true'
shape_of() {
  case $1 in
    spheres)          echo "{ kind = \"sphere\", radius = 1e-3, $D }" ;;
    ellipsoids)       echo "{ kind = \"ellipsoid\", lx = 1e-3, ly_ratio = [1.0, 1.5], lz_ratio = [1.0, 1.5], $D }" ;;
    superellipsoids)  echo "{ kind = \"superellipsoid\", e1 = [0.5, 1.4], e2 = [0.5, 1.4], lx = 1e-3, ly_ratio = [1.0, 1.5], lz_ratio = [1.0, 1.5], $D }" ;;
    poly)             echo "{ kind = \"poly_superellipsoid\", e1 = [0.5, 1.4], e2 = [0.5, 1.4], lx = 1e-3, ly_ratio = [1.0, 1.5], lz_ratio = [1.0, 1.5], ex = [0.25, 0.75], ey = [0.25, 0.75], ez = [0.25, 0.75], $D }" ;;
  esac
}
paper_e() { case $1 in spheres) echo 0.633;; ellipsoids) echo 0.583;; superellipsoids) echo 0.481;; poly) echo 0.502;; esac; }
for g in spheres ellipsoids superellipsoids poly; do
  fric=0.0; [ $g = poly ] && fric=0.2
  for variant in full reduced; do
    if [ $variant = full ]; then
      n=5000; ke=1e-5; csteps=200000; strain=0.40; shear_dt=1e-5; every=1000; name=triaxial_$g; stime=42.0
      what="the paper's experiment: 5000 grains sheared to 40 % axial strain at dt = 1e-5 s (hours: a bench run)"
    else
      n=500; ke=1e-6; csteps=60000; strain=0.05; shear_dt=1e-4; every=200; name=triaxial_${g}_reduced; stime=6.0
      what="reduced: 500 grains to 5 % axial strain, shear dt = 1e-4 s (still 1/30 of the critical step)"
    fi
    cat > data/scenes/$name.toml <<TOML
# Triaxial compression of $g (seed section 6.2, Table 2) -- $what.
# Written by bench/triaxial/make_scenes.sh; protocol and formulas in docs/triaxial.md.
#   grains run data/scenes/$name.toml -o runs/$name && grains plot runs/$name
# Stages: generation (random placement at 0.6 scale, grown back with velocity resets),
# isotropic consolidation to 100 kPa with friction $fric (friction sets the density; paper
# void ratio $(paper_e $g)), drained shearing at a true axial strain rate of 0.01/s with
# friction 0.3 and the lateral walls servo-held at 100 kPa. Sizes: the Ottawa 20-30 sieve
# curve (data/gsd/ottawa_20_30.csv, by mass). kn/r = kt/r = 100 MPa with r = 0.3625 mm (the
# curve's number-mean diameter is 0.724 mm); density 2650 scaled by 1e6.

[domain]
min = [0, 0, 0]
max = [0.05, 0.05, 0.05]

[time]
dt = 1e-4

[[materials]]
name = "grain"
density = 2.65e9
kn = 3.625e4
kt = 3.625e4
friction = $fric

[[materials]]
name = "wall"
density = 2.65e9
kn = 3.625e4
kt = 3.625e4
friction = 0

[[particles]]
material = "grain"
count = $n
placement = "random"
initial_scale = 0.6
seed = 62
shape = $(shape_of $g)

[[walls]]
type = "box"
void_ratio = 1.0
material = "wall"

[[effects]]
type = "local_damping"
alpha = 0.3

[[stages]]
name = "generate"
stop = { steps = 20000, converged = true, check_every = 100 }
[[stages.effects]]
type = "radius_expansion"
target_scale = 1.0
duration = 0.5
[[stages.effects]]
type = "velocity_reset"
every = 100

[[stages]]
name = "consolidate"
stop = { steps = $csteps, converged = true, kinetic_energy_below = $ke, min_steps = 2000, check_every = 500 }
[[stages.effects]]
type = "triaxial"
mode = "isotropic"
confining = 1e5
[[stages.materials]]
name = "grain"
friction = $fric

[[stages]]
name = "shear"
dt = $shear_dt
stop = { time = $stime, converged = true, check_every = 100 }
[[stages.effects]]
type = "triaxial"
mode = "drained"
confining = 1e5
strain_rate = 0.01
target_strain = $strain
[[stages.effects]]
type = "triaxial_measure"
every = $every
[[stages.materials]]
name = "grain"
friction = 0.3

[output]
csv_every = $((every * 5))
vtk_every = 0
checkpoint_every = 200000
progress = true
TOML
  done
done
ls data/scenes/triaxial_*.toml
