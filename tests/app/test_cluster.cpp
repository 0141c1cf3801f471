// scripts/cluster/montecarlo.sbatch on a single-node Slurm that the test starts itself
// (Debian's slurm-wlm; auth/none, so no munge): the array of shards and the dependent merge
// job give the files of one process. Skipped, saying why, where Slurm cannot start.
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <thread>

#include "support/cli.hpp"
#include "support/sanitizers.hpp"

namespace {

namespace fs = std::filesystem;
using slamlab::testing::read_file;

int shell(const std::string& command) {
  const int raw = std::system(command.c_str());
  return (raw != -1 && WIFEXITED(raw)) ? WEXITSTATUS(raw) : -1;
}

bool port_free(int port) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return false;
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  a.sin_addr.s_addr = htonl(INADDR_ANY);
  const bool ok = bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
  close(fd);
  return ok;
}

class SlurmCluster : public ::testing::Test {
 protected:
  // A short path: slurmd's Unix sockets under it must fit in 108 bytes.
  void SetUp() override {
    char name[] = "/tmp/slamlab_slurm_XXXXXX";
    ASSERT_NE(mkdtemp(name), nullptr);
    dir_ = name;
  }
  void TearDown() override {
    // Only the daemons this test started, by the ids they wrote.
    for (const char* pid_file : {"slurmd.pid", "slurmctld.pid"}) {
      const std::string text = read_file(dir_ / pid_file);
      if (!text.empty()) kill(static_cast<pid_t>(std::stol(text)), SIGTERM);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    fs::remove_all(dir_);
  }
  std::string env() const { return "SLURM_CONF='" + (dir_ / "slurm.conf").string() + "' "; }
  std::string logs() const {
    return "slurmctld.log: " + read_file(dir_ / "slurmctld.log").substr(0, 2000) +
           "\nslurmd.log: " + read_file(dir_ / "slurmd.log").substr(0, 2000);
  }
  fs::path dir_;
};

TEST_F(SlurmCluster, JobArrayAndMergeJobGiveTheFilesOfOneProcess) {
#if defined(SLAMLAB_UNDER_ASAN)
  GTEST_SKIP() << "normal build only: the sharding and merge code is covered by the sweep tests";
#endif
  if (shell("command -v slurmctld slurmd sbatch squeue sinfo >/dev/null 2>&1") != 0) {
    GTEST_SKIP() << "Slurm is not installed (Debian package slurm-wlm): not tested";
  }
  if (geteuid() != 0) {
    GTEST_SKIP() << "slurmd needs root to start jobs as a user; not root here: not tested";
  }
  int port = 20000 + static_cast<int>(getpid() % 20000);
  while (!(port_free(port) && port_free(port + 1))) port += 2;
  const std::string d = dir_.string();
  fs::create_directories(dir_ / "state");
  fs::create_directories(dir_ / "spool");
  std::ofstream(dir_ / "slurm.conf")
      << "ClusterName=slamlabtest\nSlurmctldHost=localhost(127.0.0.1)\n"
      << "SlurmctldPort=" << port << "\nSlurmdPort=" << port + 1 << "\n"
      << "AuthType=auth/none\nCredType=cred/none\nSlurmUser=root\nSlurmdUser=root\n"
      << "StateSaveLocation=" << d << "/state\nSlurmdSpoolDir=" << d << "/spool\n"
      << "SlurmctldPidFile=" << d << "/slurmctld.pid\nSlurmdPidFile=" << d << "/slurmd.pid\n"
      << "SlurmctldLogFile=" << d << "/slurmctld.log\nSlurmdLogFile=" << d << "/slurmd.log\n"
      << "ProctrackType=proctrack/linuxproc\nTaskPlugin=task/none\n"
      << "SelectType=select/cons_tres\nSelectTypeParameters=CR_Core\n"
      << "JobAcctGatherType=jobacct_gather/none\nAccountingStorageType=accounting_storage/none\n"
      << "MpiDefault=none\nReturnToService=2\nSchedulerType=sched/builtin\n"
      << "NodeName=slamlabnode NodeAddr=127.0.0.1 NodeHostname=localhost CPUs=2 State=UNKNOWN\n"
      << "PartitionName=test Nodes=slamlabnode Default=YES MaxTime=INFINITE State=UP\n";
  if (shell(env() + "slurmctld -i -f '" + d + "/slurm.conf' >/dev/null 2>&1") != 0 ||
      shell(env() + "slurmd -N slamlabnode -f '" + d + "/slurm.conf' >/dev/null 2>&1") != 0) {
    GTEST_SKIP() << "Slurm did not start here (slurmctld/slurmd with auth/none as root): "
                 << logs();
  }
  bool idle = false;
  for (int i = 0; i < 60 && !idle; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    idle = shell(env() + "sinfo -h -o %t 2>/dev/null | grep -q idle") == 0;
  }
  if (!idle) GTEST_SKIP() << "the Slurm node never became idle: " << logs();

  // A small series: seed-localization cut to 15 s, 6 runs in 3 shards.
  std::string text =
      read_file(std::string(SLAMLAB_SOURCE_DIR) + "/scenarios/seed-localization.json");
  text = std::regex_replace(text, std::regex("\"duration\": 120"), "\"duration\": 15");
  std::ofstream(dir_ / "small.json") << text;
  const std::string scenario = (dir_ / "small.json").string();
  ASSERT_EQ(shell("cd '" + d + "' && '" SLAMLAB_EXE "' montecarlo '" + scenario +
                  "' --runs 6 --progress never --out one >/dev/null 2>&1"),
            0);
  ASSERT_EQ(shell("cd '" + d + "' && " + env() + "SLAMLAB='" SLAMLAB_EXE "' bash '" +
                  SLAMLAB_SOURCE_DIR + "/scripts/cluster/montecarlo.sbatch' --shards 3 cluster " +
                  "montecarlo '" + scenario + "' --runs 6 > submit.txt 2>&1"),
            0)
      << read_file(dir_ / "submit.txt");
  bool finished = false;
  for (int i = 0; i < 240 && !finished; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    finished = fs::exists(dir_ / "cluster/montecarlo.json");
    if (!finished && shell(env() + "squeue -h -o %r 2>/dev/null | grep -q held") == 0) break;
  }
  ASSERT_TRUE(finished) << "no merged result (jobs held, or 120 s passed): "
                        << read_file(dir_ / "submit.txt") << logs();
  for (int k = 1; k <= 3; ++k) {
    EXPECT_TRUE(fs::exists(dir_ / "cluster/parts" /
                           ("montecarlo_part_" + std::to_string(k) + "_of_3.json")));
  }
  EXPECT_EQ(read_file(dir_ / "cluster/montecarlo_nees.csv"),
            read_file(dir_ / "one/montecarlo_nees.csv"));
  // montecarlo.json records the shards' command line (their --out, less --shard); the rest is
  // the same bytes.
  auto without_command_line = [](const std::string& s) {
    return std::regex_replace(s, std::regex("\"command_line\": \"[^\"]*\""), "");
  };
  EXPECT_EQ(without_command_line(read_file(dir_ / "cluster/montecarlo.json")),
            without_command_line(read_file(dir_ / "one/montecarlo.json")));
}

}  // namespace
