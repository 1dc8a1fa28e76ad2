#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "core/atomic_file.h"
#include "core/error.h"

namespace fapx {
namespace {

namespace fs = std::filesystem;

fs::path scratch(const std::string& name) {
  fs::path dir = fs::temp_directory_path() / ("fapx_atomic_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir / name;
}

std::string contents(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(AtomicFile, WritesAndReplaces) {
  fs::path target = scratch("a.txt");
  write_file_atomically(target, [](std::ostream& out) { out << "first"; });
  write_file_atomically(target, [](std::ostream& out) { out << "second"; });
  EXPECT_EQ(contents(target), "second");
}

TEST(AtomicFile, FailureLeavesTheOldFileAndNoTemporary) {
  fs::path target = scratch("b.txt");
  write_file_atomically(target, [](std::ostream& out) { out << "good"; });
  EXPECT_THROW(write_file_atomically(target,
                                     [](std::ostream& out) {
                                       out << "half";
                                       throw Error("boom");
                                     }),
               Error);
  EXPECT_EQ(contents(target), "good");
  for (const auto& entry : fs::directory_iterator(target.parent_path())) {
    EXPECT_EQ(entry.path().string().find(".tmp."), std::string::npos) << entry.path();
  }
}

TEST(AtomicFile, MissingDirectoryIsAClearError) {
  try {
    write_bytes_atomically("/nonexistent-dir/x.bin", std::vector<std::uint8_t>{1, 2});
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()).rfind("/nonexistent-dir/x.bin: cannot create output file", 0),
              0u)
        << e.what();
  }
}

TEST(AtomicFile, ReadBytesRoundTrip) {
  fs::path target = scratch("c.bin");
  std::vector<std::uint8_t> bytes = {0, 255, 7, 10, 13};
  write_bytes_atomically(target, bytes);
  EXPECT_EQ(read_file_bytes(target), bytes);
  EXPECT_THROW(read_file_bytes(scratch("missing.bin")), Error);
}

// issue 19: -o onto a FIFO, a character device or a symlink exited 0 and left a regular
// file in its place (so -o /dev/null would have replaced /dev/null).
TEST(AtomicFile, FifoIsWrittenDirectly) {
  const fs::path fifo = scratch("pipe");
  fs::remove(fifo);
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  std::string received;
  std::thread reader([&] {
    std::ifstream in(fifo);  // blocks until the writer opens it, then reads to its close
    std::stringstream s;
    s << in.rdbuf();
    received = s.str();
  });
  write_file_atomically(fifo, [](std::ostream& out) { out << "through the pipe"; });
  reader.join();
  EXPECT_EQ(received, "through the pipe");
  struct stat info {};
  ASSERT_EQ(::lstat(fifo.c_str(), &info), 0);
  EXPECT_TRUE(S_ISFIFO(info.st_mode));
}

TEST(AtomicFile, CharacterDeviceStaysADevice) {
  write_bytes_atomically("/dev/null", std::vector<std::uint8_t>(100000, 7));
  struct stat info {};
  ASSERT_EQ(::stat("/dev/null", &info), 0);
  EXPECT_TRUE(S_ISCHR(info.st_mode));
}

TEST(AtomicFile, SymlinkReplacesItsTargetNotTheLink) {
  const fs::path target = scratch("target.txt");
  const fs::path link = scratch("link.txt");
  write_file_atomically(target, [](std::ostream& out) { out << "old"; });
  fs::remove(link);
  fs::create_symlink(target.filename(), link);  // relative, as ln -s makes them
  write_file_atomically(link, [](std::ostream& out) { out << "new"; });
  EXPECT_TRUE(fs::is_symlink(link));
  EXPECT_EQ(contents(target), "new");
}

TEST(AtomicFile, RefusesWhatItCanNeitherReplaceNorWrite) {
  const fs::path dangling = scratch("dangling");
  fs::remove(dangling);
  fs::create_symlink(scratch("nowhere"), dangling);
  const fs::path folder = scratch("a_folder");
  fs::create_directories(folder);
  for (const fs::path& path : {dangling, folder}) {
    try {
      write_file_atomically(path, [](std::ostream& out) { out << "x"; });
      ADD_FAILURE() << path << ": no error";
    } catch (const Error& e) {
      EXPECT_EQ(std::string(e.what()).rfind(path.string() + ": ", 0), 0u) << e.what();
      EXPECT_NE(std::string(e.what()).find("expected a regular file"), std::string::npos)
          << e.what();
    }
  }
  EXPECT_FALSE(fs::exists(scratch("nowhere")));
  EXPECT_TRUE(fs::is_directory(folder));
}

TEST(AtomicFile, KeepsThePermissionsOfTheFileItReplaces) {
  const fs::path target = scratch("mode.txt");
  write_file_atomically(target, [](std::ostream& out) { out << "1"; });
  fs::permissions(target, fs::perms::owner_read | fs::perms::owner_write);
  write_file_atomically(target, [](std::ostream& out) { out << "2"; });
  EXPECT_EQ(fs::status(target).permissions() & fs::perms::all,
            fs::perms::owner_read | fs::perms::owner_write);
}

// issue 19: a failed write named no path and no reason.
TEST(AtomicFile, FailedWriteNamesThePathAndTheReason) {
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full on this system";
  try {
    write_bytes_atomically("/dev/full", std::vector<std::uint8_t>(10, 1));
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "/dev/full: write failed: No space left on device");
  }
  // A writer that notices the failure itself (as the y4m writer does) gets the reason added.
  try {
    write_file_atomically("/dev/full", [](std::ostream& out) {
      out << std::string(1 << 17, 'x');
      if (!out) throw Error("y4m: write failed at frame 0");
    });
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()),
              "/dev/full: write failed: No space left on device (y4m: write failed at frame 0)");
  }
}

// A pid that no process has: a child that has exited and been reaped.
pid_t dead_pid() {
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  int status = 0;
  ::waitpid(child, &status, 0);
  return child;
}

// issue 19: SIGKILL left OUT.tmp.PID behind for good.
TEST(AtomicFile, StaleTemporariesOfDeadProcessesAreRemovedByTheNextWrite) {
  const fs::path folder = scratch("stale");
  fs::create_directories(folder);
  const fs::path target = folder / "out.fap";
  const fs::path stale = temporary_path_for(target, dead_pid());
  const fs::path live = temporary_path_for(target, ::getppid());  // our parent runs
  const fs::path other = folder / "notes.tmp.1";                  // not one of ours
  for (const fs::path& path : {stale, live, other}) std::ofstream(path) << "x";
  const std::vector<std::string> notes = remove_stale_temporaries(folder);
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_NE(notes[0].find(stale.string()), std::string::npos) << notes[0];
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_TRUE(fs::exists(live));
  EXPECT_TRUE(fs::exists(other));
  // write_file_atomically() runs the same clean-up once per folder.
  std::ofstream(stale) << "x";
  write_file_atomically(target, [](std::ostream& out) { out << "y"; });
  EXPECT_FALSE(fs::exists(stale));
  EXPECT_EQ(contents(target), "y");
}

// issue 19: SIGINT, SIGTERM and SIGHUP left OUT.tmp.PID behind.
TEST(AtomicFile, SignalsRemoveTheTemporaryAndStillEndTheProcess) {
  for (int signal_number : {SIGINT, SIGTERM, SIGHUP, SIGPIPE}) {
    // A signal this process was started ignoring (SIGHUP under nohup) stays ignored, as
    // it should: it ends nothing, so there is nothing to check.
    struct sigaction now {};
    ASSERT_EQ(::sigaction(signal_number, nullptr, &now), 0);
    if (now.sa_handler == SIG_IGN) {
      std::printf("signal %d is ignored by this run's parent: not checked\n", signal_number);
      continue;
    }
    const fs::path folder = scratch("signal_" + std::to_string(signal_number));
    fs::remove_all(folder);
    fs::create_directories(folder);
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      write_file_atomically(folder / "out.bin", [&](std::ostream& out) {
        out << std::string(1 << 20, 'x');
        ::kill(::getpid(), signal_number);
        out << "never";
      });
      ::_exit(3);  // not reached: the signal ends the process
    }
    int status = 0;
    ASSERT_EQ(::waitpid(child, &status, 0), child);
    EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == signal_number)
        << "signal " << signal_number << ", status " << status;
    EXPECT_TRUE(fs::is_empty(folder))
        << "signal " << signal_number << " left " << fs::directory_iterator(folder)->path();
  }
}

}  // namespace
}  // namespace fapx
