#pragma once
// Helpers of the ROS tests: a free TCP port, child processes started in their own process group
// and stopped by that id (SIGINT, then SIGKILL) when the handle goes out of scope — also when an
// assertion fails — and a roscore on a free port.
#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace polygmap::rostest {

inline int freePort() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  a.sin_port = 0;
  ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof(a));
  socklen_t n = sizeof(a);
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &n);
  const int port = ntohs(a.sin_port);
  ::close(fd);
  return port;
}

/// A child process in its own process group; stopped (the whole group: roscore's rosmaster and
/// rosout) when destroyed.
class Child {
 public:
  Child(const std::vector<std::string>& argv, const std::string& log) {
    pid_ = ::fork();
    if (pid_ == 0) {
      ::setpgid(0, 0);
      const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (fd >= 0) ::dup2(fd, 1), ::dup2(fd, 2);
      std::vector<char*> a;
      for (const auto& s : argv) a.push_back(const_cast<char*>(s.c_str()));
      a.push_back(nullptr);
      ::execv(a[0], a.data());
      std::_Exit(127);
    }
    if (pid_ > 0) ::setpgid(pid_, pid_);
  }
  ~Child() { stop(); }
  Child(const Child&) = delete;
  Child& operator=(const Child&) = delete;

  /// True while running; sets `rc` when it has exited.
  bool running() {
    if (pid_ <= 0 || exited_) return false;
    int st = 0;
    if (::waitpid(pid_, &st, WNOHANG) == pid_) {
      exited_ = true;
      rc_ = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
      ::kill(-pid_, SIGINT);  // any grandchildren it left
      return false;
    }
    return true;
  }
  /// Waits up to `timeout_s`; returns the exit code or -1 on timeout.
  int wait(double timeout_s) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (running() && std::chrono::steady_clock::now() < end) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    return running() ? -1 : rc_;
  }
  void stop() {
    if (pid_ <= 0) return;
    if (running()) {
      ::kill(-pid_, SIGINT);
      if (wait(10.0) < 0) {
        ::kill(-pid_, SIGKILL);
        int st = 0;
        ::waitpid(pid_, &st, 0);
        exited_ = true;
      }
    }
    ::kill(-pid_, SIGKILL);  // the group: roscore's children
    pid_ = -1;
  }
  int rc() const { return rc_; }

 private:
  pid_t pid_ = -1;
  bool exited_ = false;
  int rc_ = -1;
};

inline std::string readText(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

/// Environment for a private ROS master on a free port (logs under `dir`), set in this process
/// (its children inherit it). Returns the port.
inline int setupRosEnv(const std::string& dir) {
  const int port = freePort();
  const std::string uri = "http://127.0.0.1:" + std::to_string(port);
  ::setenv("ROS_MASTER_URI", uri.c_str(), 1);
  ::setenv("ROS_IP", "127.0.0.1", 1);
  ::setenv("ROS_HOME", dir.c_str(), 1);
  ::setenv("ROS_LOG_DIR", dir.c_str(), 1);
  // A pyenv python3 first on PATH breaks roscore (DEPENDENCIES.md).
  const char* path = std::getenv("PATH");
  const std::string p = std::string("/usr/bin:") + (path ? path : "");
  ::setenv("PATH", p.c_str(), 1);
  return port;
}

inline std::string binaryDir() { return std::filesystem::path(POLYGMAP_BINARY).parent_path().string(); }

}  // namespace polygmap::rostest
