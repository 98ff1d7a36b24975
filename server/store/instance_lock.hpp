// One endoswarm process per database file: an advisory flock(2) on
// `<database>.lock`, held for the life of the object and released by the
// kernel however the process ends (kill -9 included). The file holds the
// holder's PID, so that a refused second process can name it.
#pragma once

#include <string>

#include "store/sqlite.hpp"

namespace endoswarm::store {

/// Another process holds the lock.
class DatabaseInUse : public DatabaseRefused {
 public:
  DatabaseInUse(const std::string& message, long holder_pid)
      : DatabaseRefused(message), holder_pid_(holder_pid) {}
  /// The PID the lock file names (0 if it names none).
  long holder_pid() const noexcept { return holder_pid_; }

 private:
  long holder_pid_;
};

class InstanceLock {
 public:
  /// Takes the lock of `database_path` (its canonical path plus ".lock", so
  /// that two spellings of one file share a lock), without waiting; throws
  /// DatabaseInUse when another process holds it, StoreError when the lock
  /// file cannot be created.
  explicit InstanceLock(const std::string& database_path);
  ~InstanceLock();
  InstanceLock(const InstanceLock&) = delete;
  InstanceLock& operator=(const InstanceLock&) = delete;

  const std::string& path() const noexcept { return path_; }

 private:
  std::string path_;
  int fd_ = -1;
};

}  // namespace endoswarm::store
