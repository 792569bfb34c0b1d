#pragma once
// A real ROS graph for the Sawyer tests: a rosmaster on a free port and the
// fake_sawyer node, started on first use, restarted if killed, stopped at exit.
#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include "vmpc/core/error.h"
#include "vmpc/testing/temp_dir.h"

extern char** environ;

namespace vmpc::sawyer::testing {

class RosGraph {
 public:
  static RosGraph& Get() {
    static RosGraph graph;
    return graph;
  }
  /// Starts (or restarts) the fake robot with these private parameters
  /// ("_name:=value"); one running with other parameters is replaced.
  void EnsureFake(const std::vector<std::string>& params = {}) {
    if (fake_ > 0 && params == params_ && waitpid(fake_, nullptr, WNOHANG) == 0) return;
    KillFake();
    std::vector<std::string> args = {VMPC_FAKE_SAWYER};
    args.insert(args.end(), params.begin(), params.end());
    fake_ = Spawn(args);
    params_ = params;
  }
  void KillFake() {
    if (fake_ <= 0) return;
    kill(fake_, SIGKILL);
    waitpid(fake_, nullptr, 0);
    fake_ = -1;
  }
  int port() const { return port_; }

 private:
  RosGraph() {
    port_ = FreePort();
    setenv("ROS_MASTER_URI", ("http://127.0.0.1:" + std::to_string(port_)).c_str(), 1);
    setenv("ROS_IP", "127.0.0.1", 1);
    setenv("ROS_HOME", home_.path().c_str(), 1);
    master_ = Spawn({"/usr/bin/rosmaster", "--core", "-p", std::to_string(port_)});
    for (int i = 0; i < 200 && !Listening(port_); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    VMPC_CHECK(Listening(port_), "rosmaster did not start on port ", port_);
  }
  ~RosGraph() {
    KillFake();
    if (master_ > 0) {
      kill(master_, SIGTERM);
      waitpid(master_, nullptr, 0);
    }
  }
  pid_t Spawn(const std::vector<std::string>& args) const {
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    // the children's output goes to a file, never to the test's stdout: a test
    // that dies leaves no child holding ctest's pipe open (ctest would wait
    // for it until its timeout)
    posix_spawn_file_actions_t files;
    posix_spawn_file_actions_init(&files);
    const std::string log = home_.path() + "/children.log";
    for (int fd : {1, 2}) posix_spawn_file_actions_addopen(&files, fd, log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    pid_t pid = -1;
    const int err = posix_spawn(&pid, argv[0], &files, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&files);
    VMPC_CHECK(err == 0, "cannot start ", args[0]);
    return pid;
  }
  static int FreePort() {
    const int s = socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    a.sin_port = 0;
    bind(s, reinterpret_cast<sockaddr*>(&a), sizeof a);
    socklen_t n = sizeof a;
    getsockname(s, reinterpret_cast<sockaddr*>(&a), &n);
    close(s);
    return ntohs(a.sin_port);
  }
  static bool Listening(int port) {
    const int s = socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    a.sin_port = htons(static_cast<uint16_t>(port));
    const bool ok = connect(s, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
    close(s);
    return ok;
  }
  vmpc::testing::TempDir home_;
  int port_ = 0;
  pid_t master_ = -1, fake_ = -1;
  std::vector<std::string> params_;
};

}  // namespace vmpc::sawyer::testing
