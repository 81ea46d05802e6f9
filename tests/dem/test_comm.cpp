// grains/dem/comm.h in a process that no mpirun started (every build, MPI or not): the
// one-rank communicator copies, counts collectives and sends nothing; and how the launcher's
// environment is read and refused (libdem/src/dem/launch.h). The many-rank side is
// tests/mpi, run under mpirun.
#include <gtest/gtest.h>

#include <cstdlib>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "dem/launch.h"
#include "grains/dem/comm.h"

using namespace grains::dem;

namespace {

// A fake environment for launcher_size_from().
std::map<std::string, std::string> g_env;
const char* fake_env(const char* name) {
  auto it = g_env.find(name);
  return it == g_env.end() ? nullptr : it->second.c_str();
}

// Sets (or unsets) one real environment variable for a test, restores it after.
class EnvVar {
 public:
  EnvVar(const char* name, const char* value) : name_(name) {
    if (const char* v = std::getenv(name)) before_ = v;
    if (value) setenv(name, value, 1);
    else unsetenv(name);
  }
  ~EnvVar() {
    if (before_) setenv(name_.c_str(), before_->c_str(), 1);
    else unsetenv(name_.c_str());
  }

 private:
  std::string name_;
  std::optional<std::string> before_;
};

}  // namespace

TEST(SerialComm, OneRankCopiesAndCountsNoTraffic) {
  Comm& c = process_comm();
  ASSERT_EQ(c.size(), 1) << "test_dem runs without mpirun";
  EXPECT_EQ(c.rank(), 0);
  const CommStats before = c.stats();
  double v[2] = {1.5, -2};
  c.max(v, 2);
  c.min(v, 2);
  EXPECT_EQ(v[0], 1.5);
  EXPECT_EQ(v[1], -2);
  std::int64_t s[2] = {(std::int64_t{1} << 62) + 1, -7};
  c.sum(s, 2);
  EXPECT_EQ(s[0], (std::int64_t{1} << 62) + 1);
  EXPECT_EQ(s[1], -7);
  std::vector<char> b = {'a', 'b'};
  c.broadcast(b, 0);
  EXPECT_EQ(b, (std::vector<char>{'a', 'b'}));
  std::vector<std::vector<char>> out(3, std::vector<char>(5, 'x'));
  c.allgather(b, out);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(out[0], b);
  std::vector<std::vector<char>> recv;
  c.alltoall({{'q', 'r', 's'}}, recv);
  ASSERT_EQ(recv.size(), 1u);
  EXPECT_EQ(recv[0], (std::vector<char>{'q', 'r', 's'}));
  // A smaller exchange reuses the buffer.
  const char* data = recv[0].data();
  c.alltoall({{'t'}}, recv);
  EXPECT_EQ(recv[0], (std::vector<char>{'t'}));
  EXPECT_EQ(recv[0].data(), data);
  c.barrier();
  const CommStats& after = c.stats();
  EXPECT_EQ(after.collectives - before.collectives, 8);
  EXPECT_EQ(after.messages, before.messages);
  EXPECT_EQ(after.bytes, before.bytes);
  EXPECT_GE(after.seconds, before.seconds);
}

TEST(SerialComm, RefusesWhatNeedsOtherRanks) {
  Comm& c = process_comm();
  std::vector<char> b;
  EXPECT_THROW(c.broadcast(b, 1), std::invalid_argument);
  std::vector<std::vector<char>> recv;
  EXPECT_THROW(c.alltoall({{}, {}}, recv), std::invalid_argument);
}

TEST(Launcher, RanksFromEachLaunchersVariable) {
  g_env.clear();
  EXPECT_EQ(launcher_size_from(fake_env).ranks, 1);
  EXPECT_EQ(launcher_size_from(fake_env).variable, nullptr);
  EXPECT_FALSE(started_by_mpirun_from(fake_env));
  g_env = {{"OMPI_COMM_WORLD_SIZE", "4"}, {"PMI_SIZE", "9"}};
  EXPECT_EQ(launcher_size_from(fake_env).ranks, 4);
  EXPECT_STREQ(launcher_size_from(fake_env).variable, "OMPI_COMM_WORLD_SIZE");
  g_env = {{"PMI_SIZE", "3"}};
  EXPECT_EQ(launcher_size_from(fake_env).ranks, 3);
  EXPECT_TRUE(started_by_mpirun_from(fake_env));
  g_env = {{"PMIX_SIZE", "5"}};
  EXPECT_EQ(launcher_size_from(fake_env).ranks, 5);
  // SLURM_NTASKS alone is an sbatch script's shell, not one of srun's tasks.
  g_env = {{"SLURM_NTASKS", "8"}};
  EXPECT_EQ(launcher_size_from(fake_env).ranks, 1);
  g_env = {{"SLURM_NTASKS", "8"}, {"SLURM_PROCID", "3"}};
  EXPECT_EQ(launcher_size_from(fake_env).ranks, 8);
  EXPECT_STREQ(launcher_size_from(fake_env).variable, "SLURM_NTASKS");
  // mpirun -np 1 is still mpirun: MPI starts; PMI_SIZE=1 alone is no launcher worth one.
  g_env = {{"OMPI_COMM_WORLD_SIZE", "1"}};
  EXPECT_EQ(launcher_size_from(fake_env).ranks, 1);
  EXPECT_TRUE(started_by_mpirun_from(fake_env));
  g_env = {{"PMI_SIZE", "1"}};
  EXPECT_FALSE(started_by_mpirun_from(fake_env));
  // What is not a positive integer is not a rank count.
  for (const char* bad : {"", "0", "-2", "abc", "2x", " 3", "99999999999"}) {
    g_env = {{"OMPI_COMM_WORLD_SIZE", bad}, {"PMI_SIZE", "2"}};
    EXPECT_EQ(launcher_size_from(fake_env).ranks, 2) << "OMPI_COMM_WORLD_SIZE='" << bad << "'";
  }
  g_env.clear();
}

TEST(Launcher, RankFromEachLaunchersVariable) {
  g_env.clear();
  EXPECT_EQ(launcher_rank_from(fake_env), 0);
  g_env = {{"OMPI_COMM_WORLD_RANK", "0"}, {"PMI_RANK", "5"}};
  EXPECT_EQ(launcher_rank_from(fake_env), 0);
  g_env = {{"OMPI_COMM_WORLD_RANK", "3"}};
  EXPECT_EQ(launcher_rank_from(fake_env), 3);
  g_env = {{"PMIX_RANK", "2"}};
  EXPECT_EQ(launcher_rank_from(fake_env), 2);
  g_env = {{"SLURM_PROCID", "7"}};
  EXPECT_EQ(launcher_rank_from(fake_env), 7);
  g_env.clear();
}

TEST(Launcher, ReadsTheProcessEnvironment) {
  EnvVar ompi("OMPI_COMM_WORLD_SIZE", "6"), pmi("PMI_SIZE", nullptr), pmix("PMIX_SIZE", nullptr);
  EXPECT_EQ(launcher_ranks(), 6);
  EnvVar none("OMPI_COMM_WORLD_SIZE", nullptr), slurm("SLURM_PROCID", nullptr);
  EXPECT_EQ(launcher_ranks(), 1);
}

TEST(Launcher, BuildWithoutMpiRefusesSeveralRanks) {
  EXPECT_EQ(launcher_refusal(1, false), "");
  EXPECT_EQ(launcher_refusal(3, true), "");
  EXPECT_EQ(launcher_refusal(3, false),
            "grains: started as one of 3 ranks (OMPI_COMM_WORLD_SIZE=3) but this build has no MPI: rebuild with "
            "libopenmpi-dev installed (make deps), or run without mpirun");
  EXPECT_NE(launcher_refusal(8, false, "SLURM_NTASKS").find("(SLURM_NTASKS=8)"), std::string::npos);
}
