// The processes a run is shared by (MPI ranks) and the few collective operations the
// engine's domain decomposition needs. A build without MPI, or a run not started by mpirun,
// has one rank and every operation is a copy: the engine calls the same code either way.
//
// Every operation is collective: all ranks call it, in the same order. Byte buffers are the
// only payload (the decomposition packs its own rows), so this header names no MPI type.
#pragma once

#include <cstdint>
#include <vector>

namespace grains::dem {

// What the collectives moved, counted since the communicator was made (bench/scale.md's
// halo volume and messages per step).
struct CommStats {
  std::int64_t messages = 0;  // point-to-point messages this rank sent (non-empty buffers)
  std::int64_t bytes = 0;     // bytes this rank sent
  std::int64_t collectives = 0;
  double seconds = 0;  // wall time inside the collectives (waiting included)
};

class Comm {
 public:
  virtual ~Comm() = default;
  virtual int rank() const = 0;
  virtual int size() const = 0;
  virtual void barrier() = 0;
  // In place, element-wise over all ranks.
  virtual void max(double* v, int n) = 0;
  virtual void min(double* v, int n) = 0;
  // Integer sums are exact, so their result does not depend on the order ranks are added
  // in (ExactSum's limbs travel this way).
  virtual void sum(std::int64_t* v, int n) = 0;
  // root's bytes to every rank.
  virtual void broadcast(std::vector<char>& bytes, int root) = 0;
  // out[r] = rank r's `mine`, on every rank.
  virtual void allgather(const std::vector<char>& mine, std::vector<std::vector<char>>& out) = 0;
  // send[r] to rank r; recv[r] from rank r (send.size() == size()). recv's buffers are
  // reused (their capacity kept), so a per-step exchange allocates only when it grows.
  virtual void alltoall(const std::vector<std::vector<char>>& send, std::vector<std::vector<char>>& recv) = 0;
  const CommStats& stats() const { return stats_; }

 protected:
  CommStats stats_;
};

// The process's communicator: every rank of mpirun when built with MPI (GRAINS_HAVE_MPI) and
// initialised, else a single rank. Valid after init_parallel().
Comm& process_comm();
// Called first thing by main(): MPI_Init_thread when built with MPI. Returns 0, or an exit
// code after printing why (a build without MPI started as one of several ranks refuses, so
// that N copies of the same run do not write over each other).
int init_parallel(int* argc, char*** argv);
// MPI_Finalize when initialised (main's last step; safe to call twice).
void finalize_parallel();
// Ends every rank at once (MPI_Abort) with exit code `code` when this process is one of
// several MPI ranks; returns otherwise. For an error on one rank: its partners may be waiting
// in a collective it will never join, and MPI_Finalize would wait for them for ever.
void abort_parallel(int code);
// Whether this build has MPI.
bool built_with_mpi();
// How many ranks the launcher started, from its environment (OMPI_COMM_WORLD_SIZE,
// PMI_SIZE, PMIX_SIZE, SLURM_NTASKS under srun): 1 when none says.
int launcher_ranks();

}  // namespace grains::dem
