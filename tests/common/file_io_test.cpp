// Tests of common/file_io.hpp: bounded reads refuse directories, endless devices and huge files
// at once; atomic writes leave the old file whole when a write fails (a full disk) or is not
// committed.
#include "common/file_io.hpp"

#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace commap {
namespace {

struct TempDir {
  std::string path;
  TempDir() {
    char t[] = "/tmp/commap-fileio-XXXXXX";
    path = ::mkdtemp(t);
  }
  ~TempDir() { std::system(("rm -rf '" + path + "'").c_str()); }
};

std::string slurp(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

TEST(ReadFile, ReadsAWholeFile) {
  TempDir d;
  std::ofstream(d.path + "/a") << "hello";
  auto r = read_file(d.path + "/a", 100);
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(std::string(r.value().begin(), r.value().end()), "hello");
}

TEST(ReadFile, RefusesADirectoryByName) {
  TempDir d;
  auto r = read_file(d.path, 100);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("is a directory"), std::string::npos) << r.error().message;
  EXPECT_NE(r.error().message.find(d.path), std::string::npos);
}

TEST(ReadFile, StopsAtTheLimitOnAnEndlessDevice) {
  auto r = read_file("/dev/zero", 1 << 20);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("larger than the limit"), std::string::npos) << r.error().message;
}

TEST(ReadFile, RefusesAHugeSparseFileBeforeReadingIt) {
  TempDir d;
  const std::string p = d.path + "/sparse";
  ASSERT_EQ(::truncate((std::ofstream(p), p.c_str()), 1LL << 30), 0);
  auto r = read_file(p, 1 << 20);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("1073741824 bytes"), std::string::npos) << r.error().message;
}

TEST(ReadFile, NamesAMissingFile) {
  auto r = read_file("/no/such/file", 10);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("/no/such/file: cannot open"), std::string::npos);
}

TEST(AtomicFile, ReplacesOnCommitAndLeavesNoTemporary) {
  TempDir d;
  const std::string p = d.path + "/out";
  std::ofstream(p) << "old";
  ASSERT_TRUE(write_file_atomic(p, std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>("new"), 3)).ok());
  EXPECT_EQ(slurp(p), "new");
  EXPECT_EQ(std::system(("test $(ls '" + d.path + "' | wc -l) -eq 1").c_str()), 0);
}

TEST(AtomicFile, WithoutCommitTheOldFileStays) {
  TempDir d;
  const std::string p = d.path + "/out";
  std::ofstream(p) << "old";
  {
    AtomicFile f;
    ASSERT_TRUE(f.open(p).ok());
    ASSERT_TRUE(f.write(std::string_view("partial")));
  }
  EXPECT_EQ(slurp(p), "old");
  EXPECT_EQ(std::system(("test $(ls '" + d.path + "' | wc -l) -eq 1").c_str()), 0);
}

// A full disk, made with RLIMIT_FSIZE in a child (writes beyond it fail with EFBIG).
TEST(AtomicFile, AFullDiskLeavesTheOldFileWhole) {
  TempDir d;
  const std::string p = d.path + "/out";
  std::ofstream(p) << "old contents";
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    ::signal(SIGXFSZ, SIG_IGN);
    rlimit lim{4096, 4096};
    ::setrlimit(RLIMIT_FSIZE, &lim);
    std::vector<std::uint8_t> big(1 << 20, 'x');
    const Status s = write_file_atomic(p, big);
    std::_Exit(!s.ok() && s.error().message.find("write failed") != std::string::npos ? 0 : 1);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << "the write did not report the failure";
  EXPECT_EQ(slurp(p), "old contents");
  EXPECT_EQ(std::system(("test $(ls '" + d.path + "' | wc -l) -eq 1").c_str()), 0);
}

TEST(AtomicFile, RefusesADirectoryAsTarget) {
  TempDir d;
  AtomicFile f;
  auto s = f.open(d.path);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("is a directory"), std::string::npos);
}

TEST(ReadFile, AFifoWithoutAWriterDoesNotHang) {
  TempDir d;
  const std::string p = d.path + "/fifo";
  ASSERT_EQ(::mkfifo(p.c_str(), 0600), 0);
  auto r = read_file(p, 100);  // would block for ever in open() without O_NONBLOCK
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_TRUE(r.value().empty());
}

TEST(AtomicFile, DevicesAreWrittenInPlaceAndAFullOneFails) {
  struct stat before {}, after {};
  ASSERT_EQ(::stat("/dev/null", &before), 0);
  ASSERT_TRUE(S_ISCHR(before.st_mode));
  const std::vector<std::uint8_t> bytes(100000, 'x');
  EXPECT_TRUE(write_file_atomic("/dev/null", bytes).ok());
  ASSERT_EQ(::stat("/dev/null", &after), 0);
  EXPECT_TRUE(S_ISCHR(after.st_mode)) << "/dev/null was replaced";
  EXPECT_EQ(after.st_rdev, before.st_rdev);
  const Status s = write_file_atomic("/dev/full", bytes);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("/dev/full: write failed"), std::string::npos) << s.error().message;
  ASSERT_EQ(::stat("/dev/full", &after), 0);
  EXPECT_TRUE(S_ISCHR(after.st_mode)) << "/dev/full was replaced";
}

TEST(AtomicFile, ASymlinkIsFollowedAndStays) {
  TempDir d;
  std::ofstream(d.path + "/target") << "old";
  ASSERT_EQ(::symlink("target", (d.path + "/link").c_str()), 0);
  ASSERT_TRUE(write_file_atomic(d.path + "/link", std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>("new"), 3)).ok());
  struct stat st {};
  ASSERT_EQ(::lstat((d.path + "/link").c_str(), &st), 0);
  EXPECT_TRUE(S_ISLNK(st.st_mode));
  EXPECT_EQ(slurp(d.path + "/target"), "new");
  EXPECT_EQ(std::system(("test $(ls '" + d.path + "' | wc -l) -eq 2").c_str()), 0);
}

// A link whose file does not exist yet: the file is made where it points (the link stays, as
// with the shell's >), through a chain of links too; a link into a missing folder names both.
TEST(AtomicFile, ADanglingSymlinkMakesItsFileAndStays) {
  TempDir d;
  const auto bytes = std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>("new"), 3);
  ASSERT_EQ(::mkdir((d.path + "/sub").c_str(), 0755), 0);
  ASSERT_EQ(::symlink("sub/made", (d.path + "/link").c_str()), 0);
  ASSERT_TRUE(write_file_atomic(d.path + "/link", bytes).ok());
  struct stat st {};
  ASSERT_EQ(::lstat((d.path + "/link").c_str(), &st), 0);
  EXPECT_TRUE(S_ISLNK(st.st_mode)) << "the link was replaced by a file";
  EXPECT_EQ(slurp(d.path + "/sub/made"), "new");
  ASSERT_EQ(::symlink((d.path + "/link2").c_str(), (d.path + "/chain").c_str()), 0);
  ASSERT_EQ(::symlink("sub/made2", (d.path + "/link2").c_str()), 0);
  ASSERT_TRUE(write_file_atomic(d.path + "/chain", bytes).ok());
  EXPECT_EQ(slurp(d.path + "/sub/made2"), "new");
  ASSERT_EQ(::lstat((d.path + "/chain").c_str(), &st), 0);
  EXPECT_TRUE(S_ISLNK(st.st_mode));
  ASSERT_EQ(::symlink("no/such/x.csv", (d.path + "/broken").c_str()), 0);
  const Status s = write_file_atomic(d.path + "/broken", bytes);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find(d.path + "/broken: cannot create " + d.path + "/no/such/x.csv, the file the symbolic link names"),
            std::string::npos) << s.error().message;
  ASSERT_EQ(::lstat((d.path + "/broken").c_str(), &st), 0);
  EXPECT_TRUE(S_ISLNK(st.st_mode));
  ASSERT_EQ(::symlink("loop", (d.path + "/loop").c_str()), 0);
  const Status l = write_file_atomic(d.path + "/loop", bytes);
  ASSERT_FALSE(l.ok());
  EXPECT_NE(l.error().message.find("too many levels of symbolic links"), std::string::npos) << l.error().message;
}

// Careless-user review, round 7: a replaced 0600 output became 0644 (mkstemp's file got the
// umask's mode), and a file with a second hard link was split without a word.
TEST(AtomicFile, AReplacedFileKeepsItsModeAndANewOneGetsTheUmasks) {
  TempDir d;
  const auto bytes = std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>("new"), 3);
  struct stat st {};
  for (const mode_t mode : {mode_t{0600}, mode_t{0755}, mode_t{0440}}) {
    const std::string f = d.path + "/f" + std::to_string(mode);
    std::ofstream(f) << "old";
    ASSERT_EQ(::chmod(f.c_str(), mode), 0);
    ASSERT_TRUE(write_file_atomic(f, bytes).ok());
    ASSERT_EQ(::stat(f.c_str(), &st), 0);
    EXPECT_EQ(st.st_mode & 0777, mode) << std::oct << mode;
    EXPECT_EQ(slurp(f), "new");
  }
  // Through a symbolic link: the mode of the file it names.
  ASSERT_EQ(::symlink("f384", (d.path + "/link").c_str()), 0);  // 384 = 0600
  ASSERT_TRUE(write_file_atomic(d.path + "/link", bytes).ok());
  ASSERT_EQ(::stat((d.path + "/f384").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  const mode_t mask = ::umask(022);
  ASSERT_TRUE(write_file_atomic(d.path + "/fresh", bytes).ok());
  ::umask(mask);
  ASSERT_EQ(::stat((d.path + "/fresh").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0644u);
}

TEST(AtomicFile, AHardLinkedFileIsReplacedUnderItsNameWithAWarning) {
  TempDir d;
  std::ofstream(d.path + "/a") << "old";
  ASSERT_EQ(::link((d.path + "/a").c_str(), (d.path + "/b").c_str()), 0);
  testing::internal::CaptureStderr();
  ASSERT_TRUE(write_text(d.path + "/a", "new").ok());
  const std::string err = testing::internal::GetCapturedStderr();
  // Atomic as every replacement (README.md, "Exit codes"): a has the new contents, b the old.
  EXPECT_EQ(slurp(d.path + "/a"), "new");
  EXPECT_EQ(slurp(d.path + "/b"), "old");
  EXPECT_NE(err.find("warning: " + d.path + "/a had 1 other hard link(s); it is now a file of its own"), std::string::npos)
      << err;
  // Once: a's new file has one link.
  testing::internal::CaptureStderr();
  ASSERT_TRUE(write_text(d.path + "/a", "again").ok());
  EXPECT_EQ(testing::internal::GetCapturedStderr(), "");
}

// A staged output put in place (commap-sim's --out set, commap-experiment report's folder): a
// link there is written through, not replaced, and a replaced file keeps its mode.
TEST(MoveIntoPlace, WritesThroughALinkAndKeepsTheMode) {
  TempDir d;
  ASSERT_EQ(::mkdir((d.path + "/stage").c_str(), 0755), 0);
  ASSERT_EQ(::mkdir((d.path + "/elsewhere").c_str(), 0755), 0);
  std::ofstream(d.path + "/elsewhere/m.csv") << "old";
  ASSERT_EQ(::symlink("elsewhere/m.csv", (d.path + "/m.csv").c_str()), 0);
  ASSERT_TRUE(write_text(d.path + "/stage/m.csv", "new").ok());
  ASSERT_TRUE(move_into_place(d.path + "/stage/m.csv", d.path + "/m.csv").ok());
  struct stat st {};
  ASSERT_EQ(::lstat((d.path + "/m.csv").c_str(), &st), 0);
  EXPECT_TRUE(S_ISLNK(st.st_mode)) << "the link was replaced by a file";
  EXPECT_EQ(slurp(d.path + "/elsewhere/m.csv"), "new");
  EXPECT_FALSE(std::filesystem::exists(d.path + "/stage/m.csv"));
  std::ofstream(d.path + "/p.csv") << "old";
  ASSERT_EQ(::chmod((d.path + "/p.csv").c_str(), 0600), 0);
  ASSERT_TRUE(write_text(d.path + "/stage/p.csv", "new").ok());
  ASSERT_TRUE(move_into_place(d.path + "/stage/p.csv", d.path + "/p.csv").ok());
  ASSERT_EQ(::stat((d.path + "/p.csv").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  EXPECT_EQ(slurp(d.path + "/p.csv"), "new");
}

// Files beside an output (a map's image, plan.tsv) go beside the file a link names.
TEST(SiblingAnchor, IsTheLinksFileForALinkAndThePathAsGivenOtherwise) {
  TempDir d;
  ASSERT_EQ(::mkdir((d.path + "/real").c_str(), 0755), 0);
  ASSERT_EQ(::symlink("real/o.yaml", (d.path + "/o.yaml").c_str()), 0);
  EXPECT_EQ(sibling_anchor(d.path + "/o.yaml"), d.path + "/real/o.yaml");
  EXPECT_EQ(sibling_anchor("rel/x.yaml"), "rel/x.yaml");
}

// Two outputs that are one file however spelt, before either exists too (careless-user review,
// round 6: -o a dangling link and --censored the file it names wrote one file, exit 0).
TEST(SameOutput, ALinkAndItsFileAreOneOutputBeforeTheFileExists) {
  TempDir d;
  const std::string a = d.path + "/a.csv";
  ASSERT_EQ(::symlink("a.csv", (d.path + "/to-a").c_str()), 0);
  EXPECT_TRUE(same_output(d.path + "/to-a", a));
  EXPECT_TRUE(same_output(a, d.path + "/./a.csv"));
  EXPECT_FALSE(same_output(a, d.path + "/b.csv"));
  EXPECT_FALSE(same_output("-", "-"));
  EXPECT_FALSE(same_output("", a));
  EXPECT_EQ(written_path(d.path + "/to-a"), a);
  std::ofstream(a) << "x";
  ASSERT_EQ(::link(a.c_str(), (d.path + "/hard").c_str()), 0);
  EXPECT_TRUE(same_output(d.path + "/hard", d.path + "/to-a"));
  ASSERT_EQ(::symlink("loop", (d.path + "/loop").c_str()), 0);
  EXPECT_FALSE(same_output(d.path + "/loop", a));
}

// write_text, the one text writer of the tools: the same temporary-and-rename path.
TEST(WriteText, ReplacesWholeAndAFailureNamesTheFileAndKeepsTheOld) {
  TempDir d;
  const std::string p = d.path + "/out.txt";
  std::ofstream(p) << "old";
  ASSERT_TRUE(write_text(p, "new text\n").ok());
  EXPECT_EQ(slurp(p), "new text\n");
  EXPECT_EQ(std::system(("test $(ls '" + d.path + "' | wc -l) -eq 1").c_str()), 0);
  // A folder that does not exist: the error names the file; a directory as the target too.
  const Status missing = write_text(d.path + "/no/such/out.txt", "x");
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find(d.path + "/no/such/out.txt"), std::string::npos) << missing.error().message;
  const Status dir = write_text(d.path, "x");
  ASSERT_FALSE(dir.ok());
  EXPECT_NE(dir.error().message.find(d.path), std::string::npos) << dir.error().message;
  EXPECT_EQ(slurp(p), "new text\n");
}

TEST(SameFile, SeesThroughSpelling) {
  TempDir d;
  std::ofstream(d.path + "/a") << "x";
  EXPECT_TRUE(same_file(d.path + "/a", d.path + "/./a"));
  EXPECT_FALSE(same_file(d.path + "/a", d.path + "/b"));
}

}  // namespace
}  // namespace commap
