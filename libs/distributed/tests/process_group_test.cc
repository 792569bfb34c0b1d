#include "vmpc/distributed/process_group.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "vmpc/core/fs.h"
#include "vmpc/testing/error_of.h"
#include "vmpc/testing/field_list.h"
#include "vmpc/testing/temp_dir.h"

extern char** environ;

namespace vmpc::distributed {
namespace {

using vmpc::testing::ErrorOf;
using vmpc::testing::TempDir;

struct Proc {
  pid_t pid = 0;
  std::string log;
};

/// Starts the worker with extra environment variables, output to `log`.
Proc Start(const std::vector<std::string>& args, const std::vector<std::string>& env, const std::string& log) {
  std::vector<std::string> e(env);
  for (char** p = environ; *p; ++p) e.push_back(*p);
  std::vector<char*> envp, argv;
  for (auto& s : e) envp.push_back(s.data());
  envp.push_back(nullptr);
  std::vector<std::string> a = {VMPC_DISTRIBUTED_WORKER};
  a.insert(a.end(), args.begin(), args.end());
  for (auto& s : a) argv.push_back(s.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&fa, 1, 2);
  Proc p;
  p.log = log;
  EXPECT_EQ(posix_spawn(&p.pid, argv[0], &fa, nullptr, argv.data(), envp.data()), 0);
  posix_spawn_file_actions_destroy(&fa);
  return p;
}

int Wait(const Proc& p) {
  int status = 0;
  waitpid(p.pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::vector<double> ReadNumbers(const std::string& path) {
  std::ifstream in(path);
  std::vector<double> v;
  for (double x; in >> x;) v.push_back(x);
  return v;
}

TEST(Distributed, TheConfigKeysReadAndWriteThroughTheirOneFieldList) {
  DistributedOptions o;
  o.file_store = "/tmp/store";
  o.timeout_s = 30;
  o.bucket_mb = 0.5;
  vmpc::testing::ExpectFieldListRoundTrip(o, "distributed.bucket_mb", "distributed.bucket_bytes");
  EXPECT_EQ(o.bucket_bytes(), 512u << 10);
  DistributedOptions none;
  none.world_size = 2;
  none.bucket_mb = 0;
  EXPECT_EQ(ErrorOf([&] { ProcessGroup::Create(none); }), "distributed.bucket_mb must be > 0, got 0");
}

TEST(Distributed, EnvironmentFollowsTorchrun) {
  setenv("WORLD_SIZE", "4", 1);
  setenv("RANK", "3", 1);
  setenv("MASTER_ADDR", "10.0.0.7", 1);
  setenv("MASTER_PORT", "29511", 1);
  DistributedOptions o = FromEnvironment();
  EXPECT_EQ(o.world_size, 4);
  EXPECT_EQ(o.rank, 3);
  EXPECT_EQ(o.master_addr, "10.0.0.7");
  EXPECT_EQ(o.master_port, 29511);
  EXPECT_TRUE(o.enabled());
  setenv("RANK", "4", 1);
  EXPECT_EQ(ErrorOf([] { FromEnvironment(); }), "environment variable RANK=4 is out of range [0, 3]");
  setenv("WORLD_SIZE", "two", 1);
  EXPECT_EQ(ErrorOf([] { FromEnvironment(); }), "environment variable WORLD_SIZE='two' is not an integer");
  for (const char* v : {"WORLD_SIZE", "RANK", "MASTER_ADDR", "MASTER_PORT"}) unsetenv(v);
  EXPECT_FALSE(FromEnvironment().enabled());
}

// Two processes with Gloo end where one process training on the union of
// their batches ends (plain SGD, 5 steps), through both stores.
TEST(Distributed, TwoRanksMatchOneProcessOnTheUnionOfTheirBatches) {
  TempDir dir;
  const std::string d = dir.path();
  ASSERT_EQ(Wait(Start({"single", d + "/single.txt"}, {}, d + "/single.log")), 0) << ReadTextFile(d + "/single.log");
  const auto single = ReadNumbers(d + "/single.txt");
  ASSERT_GT(single.size(), 100u);
  const std::string port = std::to_string(20000 + getpid() % 20000);
  for (const std::string store : {"file", "tcp"}) {
    std::vector<Proc> ranks;
    for (int r = 0; r < 2; ++r) {
      std::vector<std::string> args = {"ddp", d + "/" + store + std::to_string(r) + ".txt"};
      if (store == "file") args.push_back(d + "/store");
      ranks.push_back(Start(args, {"RANK=" + std::to_string(r), "WORLD_SIZE=2", "MASTER_ADDR=127.0.0.1",
                                   "MASTER_PORT=" + port},
                            d + "/" + store + std::to_string(r) + ".log"));
    }
    for (int r = 0; r < 2; ++r) ASSERT_EQ(Wait(ranks[r]), 0) << ReadTextFile(ranks[r].log);
    for (int r = 0; r < 2; ++r) {
      const auto p = ReadNumbers(d + "/" + store + std::to_string(r) + ".txt");
      ASSERT_EQ(p.size(), single.size());
      double worst = 0;
      for (size_t i = 0; i < p.size(); ++i)
        worst = std::max(worst, std::abs(p[i] - single[i]) / std::max(1e-3, std::abs(single[i])));
      EXPECT_LT(worst, 1e-4) << store << " store, rank " << r;
    }
  }
}

// A rank alone (its partner never starts) fails with a clear error in time.
TEST(Distributed, AMissingRankIsAClearErrorNotAHang) {
  TempDir dir;
  const Proc p = Start({"ddp", dir.path() + "/p.txt", dir.path() + "/store", "2"}, {"RANK=0", "WORLD_SIZE=2"},
                       dir.path() + "/p.log");
  EXPECT_EQ(Wait(p), 1);
  const std::string log = ReadTextFile(p.log);
  EXPECT_NE(log.find("distributed: rank 0 of 2 could not join the group at file store " + dir.path() +
                     "/store within 2 s (distributed.timeout_s): are all 2 ranks started"),
            std::string::npos)
      << log;
  EXPECT_EQ(log.find("frame #0"), std::string::npos) << "no C++ backtrace in the message";
}

}  // namespace
}  // namespace vmpc::distributed
