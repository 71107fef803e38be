// One experiment process per output folder. Two processes resuming the same --out would run
// the same cells and race on their temporary files (one's rename found the other's file gone):
// the second is refused instead of waiting, since it has nothing to add that the first is not
// already writing (docs/experiments.md, "One process per folder").
#pragma once

#include <string>

namespace trackbench::experiments {

// An exclusive flock(2) on DIR/.experiment.lock, held for the object's life (and released by the
// kernel if the process dies, so a killed run never leaves the folder locked). The file holds
// "pid PID on HOST" of the holder, for the message of the one refused.
class FolderLock {
 public:
  // Creates the folder if needed. Throws ConfigError "--out DIR: ... (pid PID on HOST) ..." when
  // another process holds it.
  explicit FolderLock(const std::string& dir);
  ~FolderLock();
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

 private:
  int fd_ = -1;
};

}  // namespace trackbench::experiments
