// Files read with a size bound and written through a temporary file and a rename: the one way
// every layer and tool touches the file system. A reader never takes more than it was allowed
// (a directory, /dev/zero or a 1 GB sparse file is an error naming the file, not an
// allocation), and a writer never leaves a truncated file where the old one was (a full disk or
// a crash leaves the old file whole). Used at start-up and by tools, never by the control loop.
#pragma once

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "common/result.hpp"

namespace commap {

inline std::string errno_text(int e) { return std::strerror(e); }

// Reads all of `path` (or standard input for "-"), refusing directories and anything larger
// than max_bytes. Regular files are checked by size before anything is read, so a huge or
// sparse file fails at once; other files (pipes, devices) are read up to max_bytes + 1.
inline Result<std::vector<std::uint8_t>> read_file(const std::string& path, std::size_t max_bytes) {
  const bool is_stdin = path == "-";
  // O_NONBLOCK: opening a FIFO that has no writer would block for ever; it is cleared again at
  // once, so a pipe with a writer is read normally and one without reads as empty.
  const int fd = is_stdin ? STDIN_FILENO : ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NOCTTY | O_NONBLOCK);
  if (fd < 0) return Error{path + ": cannot open: " + errno_text(errno)};
  if (!is_stdin) ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK);
  struct Closer {
    int fd;
    bool owned;
    ~Closer() { if (owned) ::close(fd); }
  } closer{fd, !is_stdin};
  struct stat st {};
  if (::fstat(fd, &st) != 0) return Error{path + ": cannot stat: " + errno_text(errno)};
  if (S_ISDIR(st.st_mode)) return Error{path + ": is a directory, not a file"};
  if (S_ISREG(st.st_mode) && static_cast<std::uint64_t>(st.st_size) > max_bytes)
    return Error{path + ": " + std::to_string(st.st_size) + " bytes, larger than the limit of " +
                 std::to_string(max_bytes) + " bytes"};
  std::vector<std::uint8_t> bytes;
  if (S_ISREG(st.st_mode)) bytes.reserve(static_cast<std::size_t>(st.st_size));
  std::uint8_t buf[65536];
  for (;;) {
    const ssize_t got = ::read(fd, buf, sizeof buf);
    if (got < 0) {
      if (errno == EINTR) continue;
      return Error{path + ": read failed: " + errno_text(errno)};
    }
    if (got == 0) break;
    if (bytes.size() + static_cast<std::size_t>(got) > max_bytes)
      return Error{path + ": larger than the limit of " + std::to_string(max_bytes) + " bytes"};
    bytes.insert(bytes.end(), buf, buf + got);
  }
  return bytes;
}

// True when a and b name the same existing file (same device and inode), however spelt.
inline bool same_file(const std::string& a, const std::string& b) {
  struct stat sa {}, sb {};
  if (::stat(a.c_str(), &sa) != 0 || ::stat(b.c_str(), &sb) != 0) return false;
  return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
}

// The end of a chain of symbolic links that names no file yet: where a write through `path`
// creates its file (as the shell's > does). `path` itself when it is no link. Relative links
// are taken from their own folder. An Error for a loop or a link that cannot be read.
inline Result<std::string> dangling_link_target(const std::string& path) {
  std::string at = path;
  for (int hops = 0; hops < 40; ++hops) {
    struct stat lst {};
    if (::lstat(at.c_str(), &lst) != 0 || !S_ISLNK(lst.st_mode)) return at;
    std::string to(static_cast<std::size_t>(lst.st_size > 0 ? lst.st_size : 4095) + 1, '\0');
    const ssize_t n = ::readlink(at.c_str(), to.data(), to.size());
    if (n <= 0 || static_cast<std::size_t>(n) >= to.size()) return Error{path + ": cannot read the symbolic link " + at};
    to.resize(static_cast<std::size_t>(n));
    const std::size_t slash = at.rfind('/');
    at = (to.front() == '/' || slash == std::string::npos) ? to : at.substr(0, slash + 1) + to;
  }
  return Error{path + ": too many levels of symbolic links"};
}

// The file a write to `path` ends up in (AtomicFile's target): the file a link names, whether it
// exists yet or not; `path` itself otherwise (and for a loop, which the write refuses).
inline std::string written_path(const std::string& path) {
  if (path.empty() || path == "-") return path;
  if (char* real = ::realpath(path.c_str(), nullptr)) {
    std::string r = real;
    std::free(real);
    return r;
  }
  auto t = dangling_link_target(path);
  return t.ok() ? t.value() : path;
}

// Where files that go beside an output at `path` belong (a map's image, an experiment's
// plan.tsv): beside written_path's file when `path` is a symbolic link, else beside `path` as
// given (its spelling kept for messages).
inline std::string sibling_anchor(const std::string& path) {
  struct stat st {};
  return ::lstat(path.c_str(), &st) == 0 && S_ISLNK(st.st_mode) ? written_path(path) : path;
}

// True when writing a and b would write one file, however spelt: ./a.csv and a.csv, a link and
// the file it names (also before that file exists), hard links. Neither "-" nor "".
inline bool same_output(const std::string& a, const std::string& b) {
  if (a.empty() || b.empty() || a == "-" || b == "-") return false;
  if (a == b || same_file(a, b)) return true;
  std::error_code ea, eb;
  const auto where = [](const std::string& p, std::error_code& e) {
    return std::filesystem::weakly_canonical(std::filesystem::absolute(written_path(p), e), e).lexically_normal();
  };
  const auto wa = where(a, ea), wb = where(b, eb);
  return !ea && !eb && wa == wb;
}

// True when two outputs of one run would be written to one place: one file (same_output), or
// both standard output ("-"), where the two would be interleaved.
inline bool one_destination(const std::string& a, const std::string& b) {
  return (a == "-" && b == "-") || same_output(a, b);
}

// Flushes standard output. A failed write there, now or earlier (a full disk, /dev/full), is an
// Error naming it, with the reason when the flush gives one; the error indicator is cleared, so
// that a program that reports it does not report it a second time on its way out.
inline Status flush_stdout() {
  errno = 0;
  const bool flushed = std::fflush(stdout) == 0;
  const int e = errno;
  if (flushed && !std::ferror(stdout)) return Done{};
  std::clearerr(stdout);
  return Error{"standard output: write failed" + (!flushed && e != 0 ? " (" + errno_text(e) + ")" : std::string())};
}

// The mode a new output gets: 0666 less the umask, as the shell's > gives.
inline mode_t new_file_mode() {
  const mode_t mask = ::umask(0);
  ::umask(mask);
  return 0666 & ~mask;
}

// Replacing a file that has other hard links by a rename gives `path` a new file and leaves the
// others the old contents. Writing in place would keep them one file but is not atomic (a
// failed write would leave every link truncated), so outputs keep the rename and say so, once:
// the new file has one link. On standard error, after the program's name as every message.
inline void warn_split_hard_link(const std::string& path, nlink_t links) {
  if (links <= 1) return;
  std::fprintf(stderr,
               "%s: warning: %s had %ju other hard link(s); it is now a file of its own, and they keep the old "
               "contents\n",
               program_invocation_short_name, path.c_str(), static_cast<std::uintmax_t>(links - 1));
}

// A file written under a temporary name in the target's folder and renamed over the target by
// commit(): readers see the old file or the whole new one, never a part. Without commit() (an
// error, an exception) the temporary file is removed and the target is untouched. "-" writes
// to standard output directly, and so does an existing device or FIFO (/dev/null, /dev/full):
// they are written in place, never replaced. A symbolic link is followed (its file is
// replaced; the link stays), and so is one whose file does not exist yet: the file is created
// where the link points, as the shell's > does, and the link stays.
class AtomicFile {
 public:
  AtomicFile() = default;
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  ~AtomicFile() { abandon(); }

  Status open(const std::string& path) {
    abandon();
    path_ = path;
    target_ = path;
    in_place_ = false;
    via_link_ = false;
    keep_mode_.reset();
    links_ = 1;
    if (path == "-") {
      file_ = stdout;
      return Done{};
    }
    struct stat st {};
    if (::stat(path.c_str(), &st) == 0) {
      if (S_ISDIR(st.st_mode)) return Error{path + ": is a directory"};
      if (!S_ISREG(st.st_mode)) {
        // A device or a FIFO (/dev/null, /dev/full, a pipe): written in place, never replaced
        // by a regular file; a write error still fails commit().
        const int fd = ::open(path.c_str(), O_WRONLY | O_CLOEXEC | O_NOCTTY | O_NONBLOCK);
        if (fd < 0) return Error{path + ": cannot open for writing: " + errno_text(errno)};
        ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK);
        file_ = ::fdopen(fd, "wb");
        if (file_ == nullptr) {
          ::close(fd);
          return Error{path + ": cannot open for writing"};
        }
        in_place_ = true;
        return Done{};
      }
      // The replacement keeps the file's permission bits (a 0600 output stays 0600) and, of a
      // file with other hard links, splits this name off (commit() warns; README.md, "Exit codes").
      keep_mode_ = st.st_mode & 0777;
      links_ = st.st_nlink;
      // A symbolic link is followed: the file it names is replaced, the link stays.
      if (char* real = ::realpath(path.c_str(), nullptr)) {
        target_ = real;
        std::free(real);
      }
    } else if (errno == ELOOP) {
      return Error{path + ": too many levels of symbolic links"};
    } else if (errno == ENOENT) {
      // A dangling link (or a chain of them): renaming over it would replace the link by a
      // file. The file it names is made instead; a link whose folder is missing fails below,
      // in mkstemp, naming the link and the file.
      auto at = dangling_link_target(path);
      if (!at) return at.error();
      if (at.value() != path) {
        target_ = at.value();
        via_link_ = true;
      }
    }
    // Past a file-size limit (ulimit -f) the kernel sends SIGXFSZ, which kills the process and
    // leaves the temporary file behind; ignored, the write fails with EFBIG instead, which
    // commit() reports and the temporary file is removed.
    static const bool xfsz_ignored = (std::signal(SIGXFSZ, SIG_IGN), true);
    (void)xfsz_ignored;
    tmp_ = target_ + ".tmp.XXXXXX";
    const int fd = ::mkstemp(tmp_.data());
    if (fd < 0) {
      const int e = errno;
      tmp_.clear();
      if (via_link_) return Error{path + ": cannot create " + target_ + ", the file the symbolic link names: " + errno_text(e)};
      return Error{path + ": cannot create a file there: " + errno_text(e)};
    }
    // mkstemp makes the file 0600; a new output gets the usual umask-governed mode, a replaced
    // one the mode it had.
    ::fchmod(fd, keep_mode_ ? *keep_mode_ : new_file_mode());
    file_ = ::fdopen(fd, "wb");
    if (file_ == nullptr) {
      ::close(fd);
      ::unlink(tmp_.c_str());
      tmp_.clear();
      return Error{path + ": cannot open for writing"};
    }
    return Done{};
  }
  std::FILE* stream() const { return file_; }
  bool write(std::span<const std::uint8_t> bytes) {
    return file_ != nullptr && std::fwrite(bytes.data(), 1, bytes.size(), file_) == bytes.size();
  }
  bool write(std::string_view text) {
    return file_ != nullptr && std::fwrite(text.data(), 1, text.size(), file_) == text.size();
  }
  // What a write() that just failed means, with errno's reason: the file is left as it was; of
  // standard output, whose error indicator is cleared (reported here, not again on the way out
  // by finish_stdout), that it failed.
  Error write_error() const {
    const int e = errno ? errno : EIO;
    if (file_ == stdout) {
      std::clearerr(stdout);
      return Error{"standard output: write failed (" + errno_text(e) + ")"};
    }
    return Error{path_ + ": write failed (" + errno_text(e) + "); the file was left as it was"};
  }
  // Flushes, syncs and renames over the target. Any write error since open() (a full disk
  // included) makes this fail, and the target stays as it was.
  Status commit() {
    if (file_ == nullptr) return Error{path_ + ": not open"};
    if (file_ == stdout) {
      file_ = nullptr;
      return flush_stdout();
    }
    if (in_place_) {
      const bool ok = std::fflush(file_) == 0 && !std::ferror(file_);
      const int e = errno;
      const bool closed = std::fclose(file_) == 0;
      file_ = nullptr;
      if (!ok || !closed) return Error{path_ + ": write failed (" + errno_text(e ? e : EIO) + ")"};
      return Done{};
    }
    const bool write_ok = std::fflush(file_) == 0 && !std::ferror(file_) && ::fsync(::fileno(file_)) == 0;
    const int e = errno;
    const bool close_ok = std::fclose(file_) == 0;
    file_ = nullptr;
    if (!write_ok || !close_ok) {
      ::unlink(tmp_.c_str());
      tmp_.clear();
      return Error{path_ + ": write failed (" + errno_text(e ? e : EIO) + "); the file was left as it was"};
    }
    if (::rename(tmp_.c_str(), target_.c_str()) != 0) {
      const int re = errno;
      ::unlink(tmp_.c_str());
      tmp_.clear();
      return Error{path_ + ": cannot replace: " + errno_text(re)};
    }
    tmp_.clear();
    warn_split_hard_link(path_, links_);
    return Done{};
  }

 private:
  void abandon() {
    if (file_ != nullptr && file_ != stdout) std::fclose(file_);
    file_ = nullptr;
    if (!tmp_.empty()) ::unlink(tmp_.c_str());
    tmp_.clear();
  }
  std::string path_, target_, tmp_;  // target_: path_ with a symbolic link resolved
  std::FILE* file_ = nullptr;
  bool in_place_ = false;  // a device or FIFO, written directly
  bool via_link_ = false;  // target_ is the file a dangling symbolic link names
  std::optional<mode_t> keep_mode_;  // the permission bits of the file replaced, if any
  nlink_t links_ = 1;                // its hard links
};

// The whole of `bytes` into `path`, atomically.
inline Status write_file_atomic(const std::string& path, std::span<const std::uint8_t> bytes) {
  AtomicFile f;
  if (Status s = f.open(path); !s) return s;
  if (!f.write(bytes)) return f.write_error();
  return f.commit();
}

// The whole of `text` into `path`, atomically: the one way a tool writes a text file. Every
// error names the file.
inline Status write_text(const std::string& path, std::string_view text) {
  return write_file_atomic(path, std::span<const std::uint8_t>(reinterpret_cast<const std::uint8_t*>(text.data()), text.size()));
}

// Puts `staged`, a whole file written in a staging folder on the same file system, in place of
// `path` as AtomicFile's commit() would: a rename that keeps the replaced file's permission
// bits; through a symbolic link (also one whose file is not made yet), or onto a device, a
// write through AtomicFile, which follows the link. `staged` is gone afterwards either way.
inline Status move_into_place(const std::string& staged, const std::string& path) {
  struct stat st {};
  const bool exists = ::lstat(path.c_str(), &st) == 0;
  if (!exists || S_ISREG(st.st_mode)) {
    if (exists) ::chmod(staged.c_str(), st.st_mode & 0777);
    if (::rename(staged.c_str(), path.c_str()) != 0) {
      Error e{path + ": cannot move the new output into place: " + errno_text(errno)};
      ::unlink(staged.c_str());
      return e;
    }
    warn_split_hard_link(path, exists ? st.st_nlink : 1);
    return Done{};
  }
  // A staged output is at most a map or a picture; 1 GiB bounds the copy all the same.
  const auto bytes = read_file(staged, std::size_t{1} << 30);
  ::unlink(staged.c_str());
  if (!bytes) return bytes.error();
  return write_file_atomic(path, bytes.value());
}

}  // namespace commap
