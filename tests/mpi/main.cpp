// test_mpi's main: GoogleTest on every rank of an mpirun (tests/CMakeLists.txt runs it at 1,
// 2 and 3 ranks, and once without mpirun). Every rank runs every test in the same order, so
// the collectives inside them match. Rank 0 prints GoogleTest's usual report; the others
// print only their failures, each line naming the rank. The exit code is 1 on every rank when
// a test failed on any rank, so mpirun (and ctest) fail too.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <string>

#include "grains/dem/comm.h"

namespace {

class RankFailures : public testing::EmptyTestEventListener {
 public:
  explicit RankFailures(int rank) : rank_(rank) {}
  // The test's name is kept here: UnitTest::current_test_info() would take the lock
  // GoogleTest holds while it reports a result (a deadlock).
  void OnTestStart(const testing::TestInfo& t) override {
    test_ = std::string(t.test_suite_name()) + "." + t.name();
  }
  void OnTestPartResult(const testing::TestPartResult& r) override {
    if (!r.failed()) return;
    std::fprintf(stderr, "[rank %d] FAILED %s at %s:%d\n%s\n", rank_, test_.c_str(),
                 r.file_name() ? r.file_name() : "?", r.line_number(), r.summary());
  }

 private:
  int rank_;
  std::string test_;
};

}  // namespace

int main(int argc, char** argv) {
  if (int rc = grains::dem::init_parallel(&argc, &argv)) return rc;
  testing::InitGoogleTest(&argc, argv);
  grains::dem::Comm& comm = grains::dem::process_comm();
  if (comm.rank() != 0) {
    testing::TestEventListeners& listeners = testing::UnitTest::GetInstance()->listeners();
    delete listeners.Release(listeners.default_result_printer());
    listeners.Append(new RankFailures(comm.rank()));
  }
  std::int64_t failed = RUN_ALL_TESTS() != 0 ? 1 : 0;
  const std::int64_t mine = failed;
  comm.sum(&failed, 1);
  if (comm.rank() == 0 && failed > mine)
    std::fprintf(stderr, "test_mpi: tests failed on %lld of %d ranks (their lines above name them)\n",
                 static_cast<long long>(failed), comm.size());
  grains::dem::finalize_parallel();
  return failed > 0 ? 1 : 0;
}
