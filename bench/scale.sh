#!/usr/bin/env bash
# MPI scaling of grains run (bench/scale.md). Run from the repository root after building grains:
#   bash bench/scale.sh settle N        settle N poly-superellipsoids once (build/scale/pN.bin)
#   bash bench/scale.sh cmd N RANKS THREADS
#                                       print the command that runs STEPS shear steps of the
#                                       settled pN packing at RANKS x THREADS (to time it whole)
#   bash bench/scale.sh counts N RANKS...
#                                       run the pN packing at each rank count (oversubscribed:
#                                       counts, not times) and write one row per rank to
#                                       bench/results/scale/counts_pN.csv
#   bash bench/scale.sh scene RANKS THREADS [STAGE_STEPS]
#                                       the shipped data/scenes/triaxial_poly_1e5.toml, each
#                                       stage cut to STAGE_STEPS steps: time and memory per rank
#   bash bench/scale.sh callgrind N RANKS...
#                                       each rank under callgrind: instructions of the step loop
#                                       and of its MPI calls, per rank (callgrind_pN.csv; the
#                                       rows alone again from the runs made: cgrows N RANKS...)
# STEPS (environment, default 300) is fixed when a packing is settled: its checkpoint holds the
# scene's hash, --set included.
# The packing: data/scenes/triaxial_poly_reduced.toml at N grains, grown over 2000 steps,
# consolidated for 2000 (servo walls at 100 kPa), then the drained shear of the timed runs.
set -euo pipefail
main() {
GRAINS=${GRAINS:-build/bin/grains}
work=build/scale
res=bench/results/scale
mkdir -p "$work" "$res"
# The environment of the project's MPI tests (cmake/GrainsMPI.cmake): as root, oversubscribed,
# shared memory only, no binding (the ranks' threads choose their cores), waiting ranks yield.
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1 \
  OMPI_MCA_mpi_yield_when_idle=1 OMPI_MCA_hwloc_base_binding_policy=none OMPI_MCA_btl=self,vader \
  OMPI_MCA_pml=ob1 OMPI_MCA_btl_vader_single_copy_mechanism=none OMP_WAIT_POLICY=passive
scene=data/scenes/triaxial_poly_reduced.toml
# sets N STEPS: the --set list (the checkpoint carries the scene's hash, --set included).
sets() {
  echo --set "particles[0].count=$1" --set "stages[0].stop.steps=2000" --set "stages[0].effects[0].duration=0.2" \
    --set "stages[1].stop.steps=2000" --set "stages[2].stop.steps=$2" --set "output.csv_every=100" \
    --set "output.checkpoint_every=0" --set "stages[2].effects[1].every=100"
}
steps=${STEPS:-300}
mode=${1:?"usage: bench/scale.sh settle|cmd|counts|scene|callgrind|cgrows ..."}
shift
case "$mode" in
settle)
  local n=$1 dir="$work/settle_p$1"
  [ -f "$work/p$n.bin" ] && { echo "$work/p$n.bin exists"; return; }
  rm -rf "$dir"
  # shellcheck disable=SC2046
  OMP_NUM_THREADS=1 "$GRAINS" run "$scene" --threads 1 --no-progress -o "$dir" $(sets "$n" "$steps") > "$work/p$n.settle.log" 2>&1 &
  local pid=$!
  until grep -q "'shear' starts" "$dir/log.txt" 2> /dev/null; do
    kill -0 "$pid" 2> /dev/null || { echo "settling p$n failed: $work/p$n.settle.log" >&2; exit 1; }
    sleep 0.5
  done
  kill -TERM "$pid"; wait "$pid" || true
  cp "$dir/checkpoint.bin" "$work/p$n.bin"
  echo "$work/p$n.bin" ;;
cmd)
  local n=$1 np=$2 t=$3
  echo "env OMP_NUM_THREADS=$t mpirun -np $np $GRAINS run $scene --threads $t --no-progress -o $work/out_${np}x$t --resume $work/p$n.bin $(sets "$n" "$steps")" ;;
counts)
  # Every rank's MPI calls counted by a preloaded profiling library (bench/scale_mpi_counts.c).
  local n=$1 lib="$PWD/$work/libscale_mpi_counts.so"
  shift
  mpicc -O2 -shared -fPIC -o "$lib" bench/scale_mpi_counts.c
  local rows="$res/counts_p$n.csv" first=header
  : > "$rows.tmp"
  for np in "$@"; do
    local out="$work/counts_p${n}_$np"
    rm -rf "$out" "$out".mpi.*
    # shellcheck disable=SC2046
    OMP_NUM_THREADS=1 mpirun -np "$np" -x LD_PRELOAD="$lib" -x SCALE_MPI_COUNTS="$PWD/$out.mpi" "$GRAINS" run "$scene" \
      --threads 1 --no-progress -o "$out" --resume "$work/p$n.bin" $(sets "$n" "$steps") > "$out.log" 2>&1
    /usr/bin/python3 bench/scale_rows.py "$out.log" "$out.mpi" "$np" $first >> "$rows.tmp"
    first=
  done
  mv "$rows.tmp" "$rows"
  echo "$rows" ;;
callgrind)
  # Instructions of the step loop (Simulation::run) per rank, and the part inside MPI calls
  # (waiting polls included): the rest is the rank's work.
  local n=$1
  shift
  for np in "$@"; do
    local out="$work/cg_p${n}_$np"
    rm -rf "$out" "$out".cg.*
    # shellcheck disable=SC2046
    OMP_NUM_THREADS=1 mpirun -np "$np" valgrind --tool=callgrind --toggle-collect='grains::dem::Simulation::run*' \
      --callgrind-out-file="$PWD/$out.cg.%q{OMPI_COMM_WORLD_RANK}" "$GRAINS" run "$scene" --threads 1 --no-progress \
      -o "$out" --resume "$work/p$n.bin" $(sets "$n" "$steps") > "$out.log" 2>&1
  done
  main cgrows "$n" "$@" ;;
cgrows)
  # The rows of the callgrind runs already made (callgrind_annotate's inclusive costs; libmpi's
  # entry points are named PMPI_*, its MPI_* being aliases of them).
  local n=$1
  shift
  local rows="$res/callgrind_p$n.csv"
  echo "ranks,rank,run_ir,mpi_ir,work_ir,steps" > "$rows.tmp"
  for np in "$@"; do
    local out="$work/cg_p${n}_$np" made
    made=$(sed -n 's/^grains run: \([0-9]*\) steps of.*/\1/p' "$out.log")
    for ((r = 0; r < np; ++r)); do
      callgrind_annotate --inclusive=yes --threshold=100 "$out.cg.$r" 2> /dev/null | awk -v np="$np" -v r="$r" -v steps="$made" '
        { gsub(",", "", $1) }
        /PROGRAM TOTALS/ { total = $1 }
        /:P?MPI_(Allreduce|Allgather|Allgatherv|Alltoall|Bcast|Barrier|Isend|Irecv|Waitall) \[/ { mpi += $1 }
        END { printf "%d,%d,%.0f,%.0f,%.0f,%d\n", np, r, total, mpi, total - mpi, steps }' >> "$rows.tmp"
    done
  done
  mv "$rows.tmp" "$rows"
  echo "$rows" ;;
scene)
  # The shipped 1e5-grain scene at RANKS x THREADS, each stage cut to STAGE_STEPS steps (all of
  # it with STAGE_STEPS=0): every rank's time and peak memory by /usr/bin/time -v, the summary
  # in build/scale/scene_RANKSxTHREADS.log.
  local np=$1 t=$2 cut=${3:-0} out="$work/scene_${1}x$2"
  local cuts=()
  [ "$cut" = 0 ] || cuts=(--set "stages[0].stop.steps=$cut" --set "stages[1].stop.steps=$cut"
    --set "stages[1].stop.min_steps=$((cut < 2000 ? cut : 2000))" --set "stages[2].stop.steps=$cut")
  rm -rf "$out" "$out".time.*
  OMP_NUM_THREADS=$t /usr/bin/time -v -o "$out.time.all" mpirun -np "$np" sh -c 'exec /usr/bin/time -v -o "$0.time.$OMPI_COMM_WORLD_RANK" "$@"' \
    "$out" "$GRAINS" run data/scenes/triaxial_poly_1e5.toml --threads "$t" --no-progress -o "$out" "${cuts[@]}" > "$out.log" 2>&1
  grep -v '^  \(support\|shape\|touching\)' "$out.log"
  grep -H 'Elapsed\|Maximum resident' "$out".time.* ;;
*) echo "bench/scale.sh: unknown mode '$mode'" >&2; exit 2 ;;
esac
}
main "$@"
