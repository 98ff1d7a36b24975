#include "store/instance_lock.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <string_view>

namespace endoswarm::store {
namespace {

std::string lock_path_of(const std::string& database_path) {
  std::error_code ec;
  auto canonical = std::filesystem::weakly_canonical(database_path, ec);
  if (ec) canonical = std::filesystem::absolute(database_path);
  return canonical.string() + ".lock";
}

// The PID written in the lock file by its holder; 0 if none can be read.
long pid_in(int fd) {
  char text[32] = {};
  const auto n = pread(fd, text, sizeof text - 1, 0);
  if (n <= 0) return 0;
  long pid = 0;
  for (const char c : std::string_view(text, static_cast<std::size_t>(n))) {
    if (c < '0' || c > '9') break;
    pid = pid * 10 + (c - '0');
  }
  return pid;
}

}  // namespace

InstanceLock::InstanceLock(const std::string& database_path) : path_(lock_path_of(database_path)) {
  fd_ = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0)
    throw StoreError("cannot create the lock file " + path_ + ": " + std::strerror(errno));
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int error = errno;
    const long holder = error == EWOULDBLOCK ? pid_in(fd_) : 0;
    ::close(fd_);
    fd_ = -1;
    if (error != EWOULDBLOCK)
      throw StoreError("cannot lock " + path_ + ": " + std::strerror(error));
    throw DatabaseInUse(database_path + " is in use by another endoswarm process" +
                            (holder > 0 ? " (PID " + std::to_string(holder) + ")" : "") +
                            ", which holds " + path_,
                        holder);
  }
  const auto pid = std::to_string(::getpid()) + "\n";
  if (::ftruncate(fd_, 0) != 0 || ::pwrite(fd_, pid.data(), pid.size(), 0) < 0) {
    // The lock holds without the PID; a refused process then names none.
  }
}

InstanceLock::~InstanceLock() {
  if (fd_ >= 0) ::close(fd_);
}

}  // namespace endoswarm::store
