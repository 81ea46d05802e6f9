// How grains was started (by mpirun or not) and what it does about it: the pieces of
// init_parallel() (grains/dem/comm.h) that need no MPI, apart so that tests call them.
#pragma once

#include <string>

namespace grains::dem {

// Ranks the launcher environment names (launcher_ranks()), from `getenv(name)`-like
// lookups: Open MPI's OMPI_COMM_WORLD_SIZE first (Open MPI 4.1 sets it and PMIX_RANK, but no
// PMIX_SIZE), then PMI_SIZE (MPICH's Hydra, Slurm's PMI), then PMIX_SIZE, then SLURM_NTASKS
// when SLURM_PROCID says this process is one of srun's tasks (SLURM_NTASKS alone is also set
// in an sbatch script's own shell, which is one process). A value that is not a positive
// integer counts as not set. {1, nullptr} when none says.
struct LauncherSize {
  int ranks = 1;
  const char* variable = nullptr;  // the variable that said so
};
LauncherSize launcher_size_from(const char* (*lookup)(const char* name));

// This process's rank as the launcher numbers it (OMPI_COMM_WORLD_RANK, PMI_RANK,
// PMIX_RANK, SLURM_PROCID): 0 when none says. Only rank 0 prints a refusal that every rank
// makes, so N ranks print one line, not N.
int launcher_rank_from(const char* (*lookup)(const char* name));

// Whether the launcher environment says this process was started by mpirun at all (even
// `mpirun -np 1`): init_parallel() then initialises MPI; a plain start does not, since MPI's
// singleton start-up is slow and may fail in a sandbox.
bool started_by_mpirun_from(const char* (*lookup)(const char* name));

// The one stderr line a process started as one of `ranks` ranks (as `variable` says) prints
// when this build cannot join them (`have_mpi` false and ranks > 1), else "" (nothing to
// refuse): N copies of one run would write over each other's outputs.
std::string launcher_refusal(int ranks, bool have_mpi, const char* variable = "OMPI_COMM_WORLD_SIZE");

}  // namespace grains::dem
