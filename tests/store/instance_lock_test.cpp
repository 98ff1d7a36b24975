// InstanceLock: one holder per database file, whatever the spelling of its
// path, released with the object (and, by the kernel, with the process).
#include "store/instance_lock.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <optional>

#include "store/temp_dir.hpp"

namespace endoswarm::store {
namespace {

TEST(InstanceLock, ASecondHolderIsRefusedWithTheFirstOnesPid) {
  test::TempDir dir;
  const auto db = dir.file("db.sqlite");
  std::optional<InstanceLock> first(std::in_place, db);
  EXPECT_EQ(first->path(), std::filesystem::weakly_canonical(db).string() + ".lock");
  EXPECT_EQ(test::read_bytes(first->path()), std::to_string(getpid()) + "\n");
  for (const auto& spelling : {db, dir.file("./db.sqlite"), dir.file("sub/../db.sqlite")}) {
    SCOPED_TRACE(spelling);
    try {
      InstanceLock second(spelling);
      ADD_FAILURE() << "a second lock was granted";
    } catch (const DatabaseInUse& e) {
      EXPECT_EQ(e.holder_pid(), getpid());
      EXPECT_NE(std::string(e.what()).find("(PID " + std::to_string(getpid()) + ")"),
                std::string::npos)
          << e.what();
    }
  }
  first.reset();
  EXPECT_NO_THROW(InstanceLock again(db));
}

TEST(InstanceLock, AnotherProcessIsRefusedUntilTheHolderDies) {
  test::TempDir dir;
  const auto db = dir.file("db.sqlite");
  // The child takes the lock and waits for the parent to close the pipe.
  int ready[2], release[2];
  ASSERT_EQ(pipe(ready), 0);
  ASSERT_EQ(pipe(release), 0);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    InstanceLock held(db);
    char byte = 1;
    if (write(ready[1], &byte, 1) != 1) _exit(3);
    while (read(release[0], &byte, 1) > 0) {
    }
    _exit(0);
  }
  close(ready[1]);
  close(release[0]);
  char byte = 0;
  ASSERT_EQ(read(ready[0], &byte, 1), 1);
  try {
    InstanceLock mine(db);
    ADD_FAILURE() << "the lock was granted while the child holds it";
  } catch (const DatabaseInUse& e) {
    EXPECT_EQ(e.holder_pid(), child);
  }
  // Killed, not closed: the kernel releases the lock.
  kill(child, SIGKILL);
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  EXPECT_TRUE(WIFSIGNALED(status));
  close(release[1]);
  close(ready[0]);
  EXPECT_NO_THROW(InstanceLock mine(db));
}

TEST(InstanceLock, AnUncreatableLockFileIsAStoreError) {
  EXPECT_THROW(InstanceLock("/proc/no-such-dir/db.sqlite"), StoreError);
}

}  // namespace
}  // namespace endoswarm::store
