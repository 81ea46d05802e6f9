grains run data/scenes/triaxial_spheres.toml -o bench/results/triaxial/full/spheres --threads 1 --no-progress (OMP_NUM_THREADS=1, nice -n 15, timeout 6720 s, started Sun Dec 13 17:12:00 UTC 2026)
rc=0 end Sun Dec 13 19:01:22 UTC 2026 wall 6561.819545860
