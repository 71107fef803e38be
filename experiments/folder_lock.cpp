#include "experiments/folder_lock.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstring>
#include <filesystem>
#include <string>

#include "core/error.h"

namespace fs = std::filesystem;

namespace trackbench::experiments {

namespace {

std::string holder_of(int fd) {
  char text[512] = {};
  const ssize_t n = pread(fd, text, sizeof text - 1, 0);
  std::string who = n > 0 ? std::string(text, static_cast<size_t>(n)) : std::string();
  while (!who.empty() && (who.back() == '\n' || who.back() == '\0')) who.pop_back();
  return who.empty() ? std::string("a process that has not yet said who it is") : who;
}

}  // namespace

FolderLock::FolderLock(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw ConfigError("--out " + dir + ": cannot make the folder: " + ec.message());
  const std::string path = (fs::path(dir) / ".experiment.lock").string();
  fd_ = open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw ConfigError("--out " + dir + ": cannot open " + path + ": " + std::strerror(errno));
  if (flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    const std::string who = err == EWOULDBLOCK ? holder_of(fd_) : std::string();
    close(fd_);
    fd_ = -1;
    if (err == EWOULDBLOCK)
      throw ConfigError("--out " + dir + ": another trackbench experiment (" + who +
                        ") is writing this folder; wait for it to end (the same command then resumes) or choose "
                        "another folder");
    throw ConfigError("--out " + dir + ": cannot lock " + path + ": " + std::strerror(err));
  }
  char host[HOST_NAME_MAX + 1] = {};
  if (gethostname(host, sizeof host - 1) != 0) std::strcpy(host, "an unknown host");
  const std::string who = "pid " + std::to_string(getpid()) + " on " + host + "\n";
  // Written in place after the lock is ours, so the file never names a holder that is gone
  // while someone else holds it.
  if (ftruncate(fd_, 0) != 0 || pwrite(fd_, who.data(), who.size(), 0) != static_cast<ssize_t>(who.size())) {
    // The lock holds without the note; the refused process then says less about who holds it.
  }
}

FolderLock::~FolderLock() {
  if (fd_ >= 0) close(fd_);
}

}  // namespace trackbench::experiments
