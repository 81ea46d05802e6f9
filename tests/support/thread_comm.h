// Ranks as threads of one process: a Comm (grains/dem/comm.h) whose collectives meet at a
// barrier and read each other's buffers. It runs the domain decomposition's logic (every
// message, every reduction) at any rank count without mpirun, under the sanitizers too;
// the MPI tests (tests/mpi) run the same code over Open MPI.
#pragma once

#include <omp.h>

#include <algorithm>
#include <barrier>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

#include "grains/dem/comm.h"

namespace grains::testdem {

struct ThreadGroup {
  explicit ThreadGroup(int n) : ranks(n), meet(n), slots(static_cast<std::size_t>(n), nullptr) {}
  int ranks;
  std::barrier<> meet;
  std::vector<const void*> slots;  // each rank's published buffer of the current collective
};

class ThreadComm : public dem::Comm {
 public:
  ThreadComm(ThreadGroup& g, int r) : g_(g), r_(r) {}
  int rank() const override { return r_; }
  int size() const override { return g_.ranks; }
  void barrier() override { g_.meet.arrive_and_wait(); }
  void max(double* v, int n) override { reduce(v, n, [](double a, double b) { return std::max(a, b); }); }
  void min(double* v, int n) override { reduce(v, n, [](double a, double b) { return std::min(a, b); }); }
  void sum(std::int64_t* v, int n) override { reduce(v, n, [](std::int64_t a, std::int64_t b) { return a + b; }); }
  void broadcast(std::vector<char>& bytes, int root) override {
    publish(&bytes);
    std::vector<char> got = *static_cast<const std::vector<char>*>(g_.slots[static_cast<std::size_t>(root)]);
    barrier();
    bytes.swap(got);
  }
  void allgather(const std::vector<char>& mine, std::vector<std::vector<char>>& out) override {
    publish(&mine);
    out.resize(static_cast<std::size_t>(size()));
    for (int s = 0; s < size(); ++s) out[static_cast<std::size_t>(s)] = *static_cast<const std::vector<char>*>(g_.slots[static_cast<std::size_t>(s)]);
    barrier();
  }
  void alltoall(const std::vector<std::vector<char>>& send, std::vector<std::vector<char>>& recv) override {
    publish(&send);
    recv.resize(static_cast<std::size_t>(size()));
    for (int s = 0; s < size(); ++s) {
      const auto& from = *static_cast<const std::vector<std::vector<char>>*>(g_.slots[static_cast<std::size_t>(s)]);
      recv[static_cast<std::size_t>(s)].assign(from[static_cast<std::size_t>(r_)].begin(), from[static_cast<std::size_t>(r_)].end());
    }
    for (int s = 0; s < size(); ++s)
      if (s != r_ && !send[static_cast<std::size_t>(s)].empty()) {
        ++stats_.messages;
        stats_.bytes += static_cast<std::int64_t>(send[static_cast<std::size_t>(s)].size());
      }
    barrier();
  }

 private:
  void publish(const void* p) {
    ++stats_.collectives;
    g_.slots[static_cast<std::size_t>(r_)] = p;
    barrier();
  }
  template <class T, class Op>
  void reduce(T* v, int n, Op op) {
    publish(v);
    std::vector<T> r(v, v + n);
    for (int s = 0; s < size(); ++s) {
      if (s == r_) continue;
      const T* o = static_cast<const T*>(g_.slots[static_cast<std::size_t>(s)]);
      for (int k = 0; k < n; ++k) r[static_cast<std::size_t>(k)] = op(r[static_cast<std::size_t>(k)], o[k]);
    }
    barrier();  // every rank has read every other's input before any overwrites its own
    std::copy(r.begin(), r.end(), v);
  }
  ThreadGroup& g_;
  int r_;
};

// Runs body(comm) on `ranks` threads, each a rank with one OpenMP thread; rethrows the first
// exception. A rank that throws leaves the group, so that the others are not held forever.
inline void run_ranks(int ranks, const std::function<void(dem::Comm&)>& body) {
  ThreadGroup g(ranks);
  std::mutex m;
  std::exception_ptr first;
  std::vector<std::thread> t;
  for (int r = 0; r < ranks; ++r)
    t.emplace_back([&, r] {
      omp_set_num_threads(1);
      ThreadComm c(g, r);
      try {
        body(c);
      } catch (...) {
        {
          std::lock_guard<std::mutex> lock(m);
          if (!first) first = std::current_exception();
        }
        g.meet.arrive_and_drop();
      }
    });
  for (auto& th : t) th.join();
  if (first) std::rethrow_exception(first);
}

}  // namespace grains::testdem
