// grains/dem/comm.h: the one-rank communicator (every build) and, in a build with MPI
// (GRAINS_HAVE_MPI, cmake/GrainsMPI.cmake), the one over all of mpirun's ranks. This is the
// only file that names MPI; docs/mpi.md says how a run is started.
//
// CommStats count the payload a rank hands to other ranks as if sent to each directly (the
// collective's own tree or ring traffic, and the size headers exchanged first, are not
// counted): bench/scale.md's halo volume and messages per step.
#include "grains/dem/comm.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <climits>
#include <cstdlib>
#include <iostream>
#include <optional>
#include <stdexcept>
#include <string>

#include "dem/launch.h"

#ifdef GRAINS_HAVE_MPI
#include <mpi.h>
#endif

namespace grains::dem {

namespace {

// Counts one collective and the wall time spent in it, however it is left.
class Timed {
 public:
  explicit Timed(CommStats& s) : s_(s), t0_(std::chrono::steady_clock::now()) {}
  ~Timed() {
    s_.collectives += 1;
    s_.seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count();
  }
  Timed(const Timed&) = delete;
  Timed& operator=(const Timed&) = delete;

 private:
  CommStats& s_;
  std::chrono::steady_clock::time_point t0_;
};

// A positive integer, or 0 for anything else (unset, empty, "abc", "0", "-3", " 3", "2x",
// overflow).
int positive(const char* s) {
  if (!s || !std::isdigit(static_cast<unsigned char>(*s))) return 0;
  char* end = nullptr;
  errno = 0;
  long v = std::strtol(s, &end, 10);
  if (errno || *end || v <= 0 || v > INT_MAX) return 0;
  return static_cast<int>(v);
}

const char* env(const char* name) { return std::getenv(name); }

// The process alone: every collective is a copy.
class SerialComm final : public Comm {
 public:
  int rank() const override { return 0; }
  int size() const override { return 1; }
  void barrier() override { Timed t(stats_); }
  void max(double*, int) override { Timed t(stats_); }
  void min(double*, int) override { Timed t(stats_); }
  void sum(std::int64_t*, int) override { Timed t(stats_); }
  void broadcast(std::vector<char>&, int root) override {
    Timed t(stats_);
    if (root != 0) throw std::invalid_argument("broadcast: root " + std::to_string(root) + " is not a rank of 1");
  }
  void allgather(const std::vector<char>& mine, std::vector<std::vector<char>>& out) override {
    Timed t(stats_);
    out.resize(1);
    out[0].assign(mine.begin(), mine.end());
  }
  void alltoall(const std::vector<std::vector<char>>& send, std::vector<std::vector<char>>& recv) override {
    Timed t(stats_);
    if (send.size() != 1)
      throw std::invalid_argument("alltoall: " + std::to_string(send.size()) + " send buffers for 1 rank");
    recv.resize(1);
    recv[0].assign(send[0].begin(), send[0].end());
  }
};

SerialComm& serial_comm() {
  static SerialComm c;
  return c;
}

#ifdef GRAINS_HAVE_MPI

// Debian's sequential MUMPS (libdmumps_seq, under Ipopt, linked into every grains program)
// carries a fake MPI of its own that defines MPI_Init, MPI_Finalize, MPI_Comm_rank and
// MPI_Wtime, and comes before libmpi in the programs' library order: those names would bind
// to its stubs (every rank 0, MPI_Finalize doing nothing). Their profiling-interface twins
// (PMPI_*, in libmpi only) are the real ones: this file calls those four by them.

// MPI counts are int: a buffer past INT_MAX bytes cannot go as one message.
std::string too_large(const char* op, std::int64_t n) {
  return std::string("grains: MPI ") + op + " of " + std::to_string(n) +
         " bytes: more than MPI's 2^31-1 byte count (a halo or gathered state this large is a bug or a run far past "
         "one node's memory)";
}

class MpiComm final : public Comm {
 public:
  MpiComm() {
    // A communicator of our own, so that nothing else using MPI_COMM_WORLD (a library, a
    // test harness) can match our messages.
    MPI_Comm_dup(MPI_COMM_WORLD, &c_);
    PMPI_Comm_rank(c_, &rank_);
    MPI_Comm_size(c_, &size_);
    counts_.resize(size_);
    rcounts_.resize(size_);
    icounts_.resize(size_);
    displs_.resize(size_);
    requests_.reserve(2 * size_);
  }
  void free() {
    if (c_ != MPI_COMM_NULL) MPI_Comm_free(&c_);
  }
  int rank() const override { return rank_; }
  int size() const override { return size_; }
  void barrier() override {
    Timed t(stats_);
    MPI_Barrier(c_);
  }
  void max(double* v, int n) override { reduce(v, n, MPI_DOUBLE, MPI_MAX, sizeof(double)); }
  void min(double* v, int n) override { reduce(v, n, MPI_DOUBLE, MPI_MIN, sizeof(double)); }
  void sum(std::int64_t* v, int n) override { reduce(v, n, MPI_INT64_T, MPI_SUM, sizeof(std::int64_t)); }

  void broadcast(std::vector<char>& bytes, int root) override {
    Timed t(stats_);
    // Every rank checks the same root and, after the first broadcast, the same size: all
    // throw together or none does.
    if (root < 0 || root >= size_)
      throw std::invalid_argument("broadcast: root " + std::to_string(root) + " is not a rank of " +
                                  std::to_string(size_));
    std::int64_t n = rank_ == root ? static_cast<std::int64_t>(bytes.size()) : 0;
    MPI_Bcast(&n, 1, MPI_INT64_T, root, c_);
    if (n > INT_MAX) throw std::runtime_error(too_large("broadcast", n));
    if (rank_ != root) bytes.resize(static_cast<std::size_t>(n));
    if (n > 0) MPI_Bcast(bytes.data(), static_cast<int>(n), MPI_CHAR, root, c_);
    if (rank_ == root && n > 0) count(size_ - 1, n * (size_ - 1));
  }

  void allgather(const std::vector<char>& mine, std::vector<std::vector<char>>& out) override {
    Timed t(stats_);
    std::int64_t n = static_cast<std::int64_t>(mine.size());
    MPI_Allgather(&n, 1, MPI_INT64_T, counts_.data(), 1, MPI_INT64_T, c_);
    // Every rank sees every count: the check below fails on all ranks or on none.
    std::int64_t total = 0;
    for (int r = 0; r < size_; ++r) {
      displs_[r] = static_cast<int>(total);
      total += counts_[r];
      if (total > INT_MAX) throw std::runtime_error(too_large("allgather", total));
      icounts_[r] = static_cast<int>(counts_[r]);
    }
    gathered_.resize(static_cast<std::size_t>(total));
    MPI_Allgatherv(mine.data(), static_cast<int>(n), MPI_CHAR, gathered_.data(), icounts_.data(), displs_.data(),
                   MPI_CHAR, c_);
    out.resize(size_);
    for (int r = 0; r < size_; ++r) out[r].assign(gathered_.begin() + displs_[r], gathered_.begin() + displs_[r] + icounts_[r]);
    if (n > 0) count(size_ - 1, n * (size_ - 1));
  }

  // The sizes go first (MPI_Alltoall), then each non-empty buffer as one message straight
  // from send[r] into recv[r]: no packing into one contiguous buffer each way (MPI_Alltoallv
  // would need it, copying the whole halo twice a step, with int displacements over the
  // total), and a rank exchanges messages only with the ranks it shares grains with.
  void alltoall(const std::vector<std::vector<char>>& send, std::vector<std::vector<char>>& recv) override {
    Timed t(stats_);
    if (static_cast<int>(send.size()) != size_)
      throw std::invalid_argument("alltoall: " + std::to_string(send.size()) + " send buffers for " +
                                  std::to_string(size_) + " ranks");
    // A rank with a buffer past MPI's int count sends -1 to every rank, so that all of them
    // throw instead of some waiting for messages that never come.
    int oversized = -1;
    for (int r = 0; r < size_; ++r)
      if (send[r].size() > static_cast<std::size_t>(INT_MAX)) oversized = r;
    for (int r = 0; r < size_; ++r) counts_[r] = oversized >= 0 ? -1 : static_cast<std::int64_t>(send[r].size());
    MPI_Alltoall(counts_.data(), 1, MPI_INT64_T, rcounts_.data(), 1, MPI_INT64_T, c_);
    if (oversized >= 0) throw std::runtime_error(too_large("alltoall", static_cast<std::int64_t>(send[oversized].size())));
    for (int r = 0; r < size_; ++r)
      if (rcounts_[r] < 0)
        throw std::runtime_error("grains: MPI alltoall: rank " + std::to_string(r) +
                                 " has a buffer of more than MPI's 2^31-1 byte count");
    recv.resize(size_);
    requests_.clear();
    std::int64_t messages = 0, bytes = 0;
    for (int r = 0; r < size_; ++r) {
      recv[r].resize(static_cast<std::size_t>(rcounts_[r]));  // keeps the capacity it had
      if (r == rank_ || rcounts_[r] == 0) continue;
      requests_.emplace_back();
      MPI_Irecv(recv[r].data(), static_cast<int>(rcounts_[r]), MPI_CHAR, r, kTag, c_, &requests_.back());
    }
    for (int r = 0; r < size_; ++r) {
      if (r == rank_ || send[r].empty()) continue;
      requests_.emplace_back();
      // MPI_Isend's buffer is const since MPI 3.
      MPI_Isend(send[r].data(), static_cast<int>(send[r].size()), MPI_CHAR, r, kTag, c_, &requests_.back());
      messages += 1;
      bytes += static_cast<std::int64_t>(send[r].size());
    }
    std::copy(send[rank_].begin(), send[rank_].end(), recv[rank_].begin());
    MPI_Waitall(static_cast<int>(requests_.size()), requests_.data(), MPI_STATUSES_IGNORE);
    count(messages, bytes);
  }

 private:
  // Each alltoall waits for all of its messages, and messages between two ranks on one
  // communicator arrive in order: one tag serves every call.
  static constexpr int kTag = 28;

  void reduce(void* v, int n, MPI_Datatype type, MPI_Op op, std::size_t elem) {
    Timed t(stats_);
    if (n < 0) throw std::invalid_argument("reduction over " + std::to_string(n) + " values");
    MPI_Allreduce(MPI_IN_PLACE, v, n, type, op, c_);
    if (n > 0) count(size_ - 1, static_cast<std::int64_t>(elem) * n * (size_ - 1));
  }
  void count(std::int64_t messages, std::int64_t bytes) {
    stats_.messages += messages;
    stats_.bytes += bytes;
  }

  MPI_Comm c_ = MPI_COMM_NULL;
  int rank_ = 0, size_ = 1;
  // Reused by every call, so that a per-step exchange allocates only when it grows.
  std::vector<std::int64_t> counts_, rcounts_;
  std::vector<int> icounts_, displs_;
  std::vector<char> gathered_;
  std::vector<MPI_Request> requests_;
};

struct MpiState {
  bool initialised_here = false;  // we called MPI_Init_thread (so we finalize)
  bool finalized = false;
  std::optional<MpiComm> comm;  // its destructor calls no MPI (free() did)
};
MpiState& mpi_state() {
  static MpiState s;
  return s;
}

#endif  // GRAINS_HAVE_MPI

}  // namespace

LauncherSize launcher_size_from(const char* (*lookup)(const char* name)) {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE"})
    if (int n = positive(lookup(name))) return {n, name};
  if (lookup("SLURM_PROCID"))
    if (int n = positive(lookup("SLURM_NTASKS"))) return {n, "SLURM_NTASKS"};
  return {};
}

int launcher_rank_from(const char* (*lookup)(const char* name)) {
  for (const char* name : {"OMPI_COMM_WORLD_RANK", "PMI_RANK", "PMIX_RANK", "SLURM_PROCID"}) {
    const char* v = lookup(name);
    if (v && std::string(v) == "0") return 0;
    if (int r = positive(v)) return r;
  }
  return 0;
}

bool started_by_mpirun_from(const char* (*lookup)(const char* name)) {
  return positive(lookup("OMPI_COMM_WORLD_SIZE")) > 0 || launcher_size_from(lookup).ranks > 1;
}

std::string launcher_refusal(int ranks, bool have_mpi, const char* variable) {
  if (have_mpi || ranks <= 1) return "";
  const std::string n = std::to_string(ranks);
  return "grains: started as one of " + n + " ranks (" + variable + "=" + n +
         ") but this build has no MPI: rebuild with libopenmpi-dev installed (make deps), or run without mpirun";
}

int launcher_ranks() { return launcher_size_from(env).ranks; }

bool built_with_mpi() {
#ifdef GRAINS_HAVE_MPI
  return true;
#else
  return false;
#endif
}

Comm& process_comm() {
#ifdef GRAINS_HAVE_MPI
  MpiState& s = mpi_state();
  if (s.comm && !s.finalized) return *s.comm;
#endif
  return serial_comm();
}

int init_parallel(int* argc, char*** argv) {
#ifdef GRAINS_HAVE_MPI
  MpiState& s = mpi_state();
  if (s.comm || s.finalized) return 0;  // once per process (MPI cannot start again)
  if (!started_by_mpirun_from(env)) return 0;
  int initialised = 0;
  MPI_Initialized(&initialised);
  if (!initialised) {
    // Only the thread that called init_parallel() talks to MPI; OpenMP threads compute.
    int provided = MPI_THREAD_SINGLE;
    MPI_Init_thread(argc, argv, MPI_THREAD_FUNNELED, &provided);
    s.initialised_here = true;
    if (provided < MPI_THREAD_FUNNELED)
      std::cerr << "grains: warning: this MPI does not support MPI_THREAD_FUNNELED (it gave level " << provided
                << "): run with OMP_NUM_THREADS=1\n";
  }
  s.comm.emplace();
  // A grains built against another MPI than the mpirun that started it (MPICH's under Open
  // MPI's, say) starts each process as an MPI of one: N copies of one run, refused.
  const LauncherSize launched = launcher_size_from(env);
  if (launched.ranks > 1 && s.comm->size() != launched.ranks) {
    if (s.comm->rank() == 0)
      std::cerr << "grains: started as one of " << launched.ranks << " ranks (" << launched.variable << "="
                << launched.ranks << ") but MPI sees " << s.comm->size()
                << ": this grains was built against another MPI than the mpirun that started it\n";
    finalize_parallel();
    return 2;
  }
  return 0;
#else
  (void)argc;
  (void)argv;
  const LauncherSize launched = launcher_size_from(env);
  std::string why = launcher_refusal(launched.ranks, false, launched.variable);
  if (!why.empty()) {
    if (launcher_rank_from(env) == 0) std::cerr << why << "\n";
    return 2;
  }
  return 0;
#endif
}

void finalize_parallel() {
#ifdef GRAINS_HAVE_MPI
  MpiState& s = mpi_state();
  if (s.finalized || !s.comm) return;
  s.finalized = true;
  s.comm->free();
  int finalized = 0;
  MPI_Finalized(&finalized);
  if (s.initialised_here && !finalized) PMPI_Finalize();
#endif
}

void abort_parallel(int code) {
#ifdef GRAINS_HAVE_MPI
  MpiState& s = mpi_state();
  if (s.comm && !s.finalized && s.comm->size() > 1) MPI_Abort(MPI_COMM_WORLD, code);
#else
  (void)code;
#endif
}

}  // namespace grains::dem
