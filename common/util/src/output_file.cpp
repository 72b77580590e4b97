#include "cdemo/util/output_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

namespace cdemo::util {
namespace {

namespace fs = std::filesystem;

std::string why(int error) { return std::strerror(error); }

// A fully resolved spelling of `path` for comparing names: symlinks in its existing
// part resolved, "." and ".." folded (weakly_canonical never fails on a missing tail).
std::string normal_name(const std::string& path) {
  std::error_code ec;
  const auto normal = fs::weakly_canonical(fs::absolute(path, ec), ec);
  return ec ? fs::path(path).lexically_normal().string() : normal.string();
}

// The file's first bytes are SQLite's database header or a WAL header.
bool holds_sqlite(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK | O_NOCTTY);
  if (fd < 0) return false;
  std::array<unsigned char, 16> head{};
  const auto n = ::read(fd, head.data(), head.size());
  ::close(fd);
  static constexpr char kDatabase[] = "SQLite format 3";  // and its NUL: 16 bytes
  if (n == 16 && std::memcmp(head.data(), kDatabase, 16) == 0) return true;
  // WAL magic, big-endian 0x377f0682 or 0x377f0683.
  return n >= 4 && head[0] == 0x37 && head[1] == 0x7f && head[2] == 0x06 &&
         (head[3] == 0x82 || head[3] == 0x83);
}

bool same_file(const struct stat& a, const std::string& other) {
  struct stat b {};
  return ::stat(other.c_str(), &b) == 0 && a.st_dev == b.st_dev && a.st_ino == b.st_ino;
}

// Follows `path` through symlinks to the name that would be created (a dangling link's
// target). Bounded like the kernel's own resolution.
Result<std::string> follow_links(const std::string& path) {
  std::string current = path;
  for (int hops = 0; hops < 40; ++hops) {
    struct stat st {};
    if (::lstat(current.c_str(), &st) != 0 || !S_ISLNK(st.st_mode)) return current;
    std::array<char, 4096> buffer{};
    const auto n = ::readlink(current.c_str(), buffer.data(), buffer.size() - 1);
    if (n < 0) return Error{path + ": cannot read the symlink " + current + ": " + why(errno)};
    fs::path next(std::string(buffer.data(), static_cast<std::size_t>(n)));
    if (next.is_relative()) next = fs::path(current).parent_path() / next;
    current = next.string();
  }
  return Error{path + ": too many levels of symlinks"};
}

// Refuses a target that is, or belongs to, an SQLite database.
Result<void> refuse_database(const std::string& requested, const std::string& target,
                             const std::vector<std::string>& protected_paths) {
  struct stat st {};
  const bool exists = ::stat(target.c_str(), &st) == 0;
  const std::string name = normal_name(target);
  for (const auto& p : protected_paths) {
    if ((exists && same_file(st, p)) || normal_name(p) == name) {
      return Error{requested + ": refusing to write an output onto " + p +
                   " (the database this program serves, or one of its side files)"};
    }
  }
  if (exists && S_ISREG(st.st_mode) && holds_sqlite(target)) {
    return Error{requested + ": refusing to replace an SQLite database or WAL file" +
                 (requested == target ? std::string() : " (" + target + ")")};
  }
  for (const char* suffix : {"-wal", "-shm", "-journal"}) {
    const std::string_view s(suffix);
    if (name.size() > s.size() && name.compare(name.size() - s.size(), s.size(), s) == 0) {
      const std::string database = name.substr(0, name.size() - s.size());
      if (holds_sqlite(database)) {
        return Error{requested +
                     ": refusing to write an output onto a side file of the SQLite "
                     "database " +
                     database};
      }
    }
  }
  return ok_result();
}

}  // namespace

std::string safe_file_name(const std::string& name) {
  std::string out;
  for (const char c : name.substr(0, 64)) {
    const bool plain = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                       c == '.' || c == '_' || c == '-';
    out += plain ? c : '_';
  }
  if (out.empty() || out.front() == '.' || out.front() == '-') out.insert(out.begin(), '_');
  return out;
}

std::vector<std::string> database_paths(const std::string& db_path) {
  return {db_path, db_path + "-wal", db_path + "-shm", db_path + "-journal", db_path + ".lock"};
}

Result<OutputTarget> resolve_output(const std::string& path,
                                    const std::vector<std::string>& protected_paths) {
  if (path.empty()) return Error{"the output path is empty"};
  OutputTarget target;
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0) {
    if (S_ISDIR(st.st_mode)) return Error{path + ": is a directory"};
    if (S_ISCHR(st.st_mode) || S_ISFIFO(st.st_mode)) {
      // Opened by its own name: /dev/stdout's /proc link resolves to no real path.
      target.path = path;
      target.write_through = true;
      return target;
    }
    if (!S_ISREG(st.st_mode)) {
      return Error{path + ": is neither a regular file, a character device nor a FIFO"};
    }
    std::error_code ec;
    const auto real = fs::canonical(path, ec);
    if (ec) return Error{path + ": cannot resolve: " + ec.message()};
    target.path = real.string();
  } else if (errno != ENOENT) {
    return Error{path + ": " + why(errno)};
  } else {
    auto followed = follow_links(path);
    if (!followed) return followed.error();
    target.path = followed.value();
    fs::path folder = fs::path(target.path).parent_path();
    if (folder.empty()) folder = ".";
    std::error_code ec;
    if (!fs::is_directory(folder, ec)) {
      return Error{path + ": folder " + folder.string() + " does not exist"};
    }
  }
  if (auto refused = refuse_database(path, target.path, protected_paths); !refused) {
    return refused.error();
  }
  return target;
}

OutputFile::~OutputFile() { discard(); }

void OutputFile::discard() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  if (!temp_.empty()) ::unlink(temp_.c_str());
  temp_.clear();
}

Result<void> OutputFile::open(const std::string& path,
                              const std::vector<std::string>& protected_paths) {
  discard();
  requested_ = path;
  auto resolved = resolve_output(path, protected_paths);
  if (!resolved) return resolved.error();
  target_ = resolved.value();
  if (target_.write_through) {
    // O_NONBLOCK: a FIFO nobody reads fails with ENXIO instead of blocking for ever.
    fd_ = ::open(target_.path.c_str(), O_WRONLY | O_CLOEXEC | O_NOCTTY | O_NONBLOCK);
    if (fd_ < 0) {
      return Error{path + (errno == ENXIO ? std::string(": a FIFO that no process reads")
                                          : ": cannot open for writing: " + why(errno))};
    }
    const int flags = ::fcntl(fd_, F_GETFL);
    if (flags < 0 || ::fcntl(fd_, F_SETFL, flags & ~O_NONBLOCK) < 0) {
      const int e = errno;
      discard();
      return Error{path + ": cannot make the output blocking: " + why(e)};
    }
    return ok_result();
  }
  const fs::path target(target_.path);
  fs::path folder = target.parent_path();
  if (folder.empty()) folder = ".";
  std::string pattern = (folder / ("." + target.filename().string() + ".tmp-XXXXXX")).string();
  fd_ = ::mkostemp(pattern.data(), O_CLOEXEC);
  if (fd_ < 0)
    return Error{path + ": cannot create a temporary file in " + folder.string() + ": " +
                 why(errno)};
  temp_ = pattern;
  struct stat st {};
  const mode_t mode = ::stat(target_.path.c_str(), &st) == 0 ? (st.st_mode & 07777) : 0644;
  if (::fchmod(fd_, mode) != 0) {
    const int e = errno;
    discard();
    return Error{path + ": cannot set the mode of " + pattern + ": " + why(e)};
  }
  return ok_result();
}

Result<void> OutputFile::write(std::string_view bytes) {
  if (fd_ < 0) return Error{requested_ + ": not open"};
  std::size_t written = 0;
  while (written < bytes.size()) {
    const auto n = ::write(fd_, bytes.data() + written, bytes.size() - written);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int e = n < 0 ? errno : EIO;
      discard();
      return Error{requested_ + ": write failed: " + why(e)};
    }
    written += static_cast<std::size_t>(n);
  }
  return ok_result();
}

Result<void> OutputFile::commit() {
  if (fd_ < 0) return Error{requested_ + ": not open"};
  if (target_.write_through) {
    const int closed = ::close(fd_);
    fd_ = -1;
    if (closed != 0) return Error{requested_ + ": close failed: " + why(errno)};
    return ok_result();
  }
  if (::fsync(fd_) != 0) {
    const int e = errno;
    discard();
    return Error{requested_ + ": fsync failed: " + why(e)};
  }
  const int closed = ::close(fd_);
  fd_ = -1;
  if (closed != 0) {
    const int e = errno;
    discard();
    return Error{requested_ + ": close failed: " + why(e)};
  }
  if (std::rename(temp_.c_str(), target_.path.c_str()) != 0) {
    const int e = errno;
    discard();
    return Error{requested_ + ": cannot rename the temporary file over " + target_.path + ": " +
                 why(e)};
  }
  temp_.clear();
  // The rename is durable only once the folder is.
  fs::path folder = fs::path(target_.path).parent_path();
  if (folder.empty()) folder = ".";
  const int dir = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir < 0)
    return Error{requested_ + ": cannot open the folder " + folder.string() +
                 " to make the rename durable: " + why(errno)};
  const bool synced = ::fsync(dir) == 0;
  const int e = errno;
  ::close(dir);
  if (!synced)
    return Error{requested_ + ": fsync of the folder " + folder.string() + " failed: " + why(e)};
  return ok_result();
}

Result<void> write_output_file(const std::string& path, std::string_view bytes,
                               const std::vector<std::string>& protected_paths) {
  OutputFile out;
  if (auto opened = out.open(path, protected_paths); !opened) return opened.error();
  if (auto written = out.write(bytes); !written) return written.error();
  return out.commit();
}

}  // namespace cdemo::util
