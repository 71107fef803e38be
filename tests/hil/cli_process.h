// Runs trackbench and trackbench-board-emu as a user would, each in its own process, and waits on
// what they print: a test synchronises on a line ("session ... armed"), never on a sleep.
#pragma once

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

namespace trackbench::testing {

class Process {
 public:
  using Clock = std::chrono::steady_clock;

  // Starts `argv[0]` with the arguments; stdout and stderr both go to one pipe this object reads.
  explicit Process(const std::vector<std::string>& argv) {
    // Built before fork(): the child of a threaded process may only call async-signal-safe
    // functions, and malloc is not one.
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    int fds[2];
    if (::pipe2(fds, O_CLOEXEC) != 0) return;
    pid_ = ::fork();
    if (pid_ == 0) {
      ::dup2(fds[1], STDOUT_FILENO);
      ::dup2(fds[1], STDERR_FILENO);
      ::execv(args[0], args.data());
      ::_exit(127);
    }
    ::close(fds[1]);
    out_ = fds[0];
  }
  ~Process() {
    if (pid_ > 0 && !reaped_) {
      ::kill(pid_, SIGKILL);
      int status = 0;
      ::waitpid(pid_, &status, 0);
    }
    if (out_ >= 0) ::close(out_);
  }
  Process(const Process&) = delete;
  Process& operator=(const Process&) = delete;

  pid_t pid() const { return pid_; }
  void signal(int signal_number) const { ::kill(pid_, signal_number); }

  // Reads until a line containing `text` has been printed (returns that line) or `timeout`
  // passes or the process closes its output (returns "").
  std::string wait_for_line(const std::string& text, std::chrono::milliseconds timeout) {
    const auto end = Clock::now() + timeout;
    for (;;) {
      for (std::size_t start = scanned_; start < output_.size();) {
        const std::size_t nl = output_.find('\n', start);
        if (nl == std::string::npos) break;
        const std::string line = output_.substr(start, nl - start);
        start = scanned_ = nl + 1;
        if (line.find(text) != std::string::npos) return line;
      }
      if (!read_some(end)) return "";
    }
  }

  // Waits for the exit (SIGKILL after `timeout`) and reads the rest of the output. Returns the
  // exit code, or 128 + the signal's number when a signal ended it, as a shell would say.
  int wait(std::chrono::milliseconds timeout) {
    const auto end = Clock::now() + timeout;
    while (read_some(end)) {
    }
    int status = 0;
    while (::waitpid(pid_, &status, WNOHANG) == 0) {
      if (Clock::now() >= end) {
        ::kill(pid_, SIGKILL);
        ::waitpid(pid_, &status, 0);
        break;
      }
      ::usleep(1000);  // output closed, exit not yet reaped: a matter of microseconds
    }
    reaped_ = true;
    exit_status_ = status;
    return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  }
  bool ended_by_signal() const { return WIFSIGNALED(exit_status_); }
  const std::string& output() const { return output_; }

 private:
  // One read of whatever is there, waiting until `end`; false at end of output or timeout.
  bool read_some(Clock::time_point end) {
    if (out_ < 0) return false;
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(end - Clock::now()).count();
    if (left <= 0) return false;
    pollfd p{out_, POLLIN, 0};
    if (::poll(&p, 1, static_cast<int>(left)) <= 0) return false;
    char buf[4096];
    const ssize_t n = ::read(out_, buf, sizeof buf);
    if (n <= 0) return false;
    output_.append(buf, static_cast<std::size_t>(n));
    return true;
  }

  pid_t pid_ = -1;
  int out_ = -1;
  bool reaped_ = false;
  int exit_status_ = 0;
  std::string output_;
  std::size_t scanned_ = 0;
};

}  // namespace trackbench::testing
