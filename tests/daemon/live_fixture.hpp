#pragma once
// Helpers of the live licd tests: child processes, the status socket, free UDP ports.
#include <arpa/inet.h>
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>

#include <chrono>
#include <optional>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "licd/daemon/status_board.hpp"
#include "licd_fixture.hpp"

extern char** environ;

namespace licd::test {

// A child process (argv[0] resolved by PATH), killed with SIGKILL if still running at the end.
class Child {
 public:
  explicit Child(std::vector<std::string> args, const fs::path& err_file = "/dev/null",
                 std::vector<std::string> extra_env = {}) {
    std::vector<char*> envp;
    for (char** e = environ; *e != nullptr; ++e) envp.push_back(*e);
    for (auto& e : extra_env) envp.push_back(e.data());
    envp.push_back(nullptr);
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 2, err_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ok_ = posix_spawnp(&pid_, argv[0], &fa, nullptr, argv.data(), envp.data()) == 0;
    posix_spawn_file_actions_destroy(&fa);
  }
  ~Child() {
    if (pid_ > 0 && !reaped_) {
      ::kill(pid_, SIGKILL);
      ::waitpid(pid_, nullptr, 0);
    }
  }
  bool ok() const { return ok_; }
  // SIGTERM, then the exit status (-1 when it did not exit normally within timeout).
  int terminate(std::chrono::milliseconds timeout = std::chrono::milliseconds(5000)) {
    ::kill(pid_, SIGTERM);
    const auto until = std::chrono::steady_clock::now() + timeout;
    int status = 0;
    while (std::chrono::steady_clock::now() < until) {
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        reaped_ = true;
        return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    return -1;
  }

 private:
  pid_t pid_ = -1;
  bool ok_ = false, reaped_ = false;
};

inline std::optional<std::string> status_json(const fs::path& socket) {
  std::string error;
  return licd::daemon::query_status(socket.string(), 200, error);
}

// "group":{... "name":value ...} -> value text (numbers and quoted strings).
inline std::optional<std::string> status_value(const std::string& json, const std::string& group, const std::string& name) {
  std::string pattern = "\"";
  pattern += std::regex_replace(group, std::regex("[.\\[\\]]"), "\\$&");
  pattern += "\":\\{[^}]*\"";
  pattern += name;
  pattern += "\":(\"[^\"]*\"|[-0-9.e+]+)";
  const std::regex re(pattern);
  std::smatch m;
  if (!std::regex_search(json, m, re)) return std::nullopt;
  std::string v = m[1];
  if (!v.empty() && v.front() == '"') v = v.substr(1, v.size() - 2);
  return v;
}

inline bool wait_for_status(const fs::path& socket, std::chrono::milliseconds timeout) {
  const auto until = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < until) {
    if (status_json(socket)) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

inline std::string indented(const std::string& text) {
  std::string out = "  ";
  for (const char c : text) {
    out.push_back(c);
    if (c == '\n') out += "  ";
  }
  return out;
}

inline std::uint16_t free_udp_port() {
  std::uint16_t port = 0;
  ::close(bind_loopback_udp(port));
  return port;
}

}  // namespace licd::test
