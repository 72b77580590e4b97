#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "cdemo/core/result.hpp"

// Every file a program writes as an output (export, --decisions, --plot, --results, a
// cache, an outbox rewrite) goes through here (issue 26: `export c.db` replaced the
// database the store was serving, and --plot replaced /dev/full with a plain file).
//
// The rules, in this order:
//  - an empty path is refused;
//  - a symlink is FOLLOWED: the file it points to is written (replaced in its own
//    folder), the link stays a link; a dangling link creates its target;
//  - never an SQLite database or one of its side files: a file that starts with
//    SQLite's database or WAL header, a name ending in -wal, -shm or -journal beside
//    such a database, or any of `protected_paths` (the store passes its own database,
//    side files and lock, compared by device and inode as well as by name);
//  - a regular file (or a new one) is replaced atomically: a fresh temporary file in the
//    same folder, fsync'd, renamed over the target, the folder fsync'd; every step's
//    result is checked;
//  - a character device or a FIFO is written through (opened without truncating or
//    replacing it; a FIFO only when a reader has it open, else refused at once rather
//    than blocking); a directory, socket or block device is refused.
namespace cdemo::util {

// Where the bytes will go once `path` passed the rules.
struct OutputTarget {
  std::string path;            // the file written (a symlink resolved)
  bool write_through = false;  // a device or FIFO: written in place, never replaced
};

// Checks the rules without writing anything ("<path>: <why>" on refusal).
[[nodiscard]] Result<OutputTarget> resolve_output(
    const std::string& path, const std::vector<std::string>& protected_paths = {});

// Writes `bytes` to `path` under the rules.
[[nodiscard]] Result<void> write_output_file(const std::string& path, std::string_view bytes,
                                             const std::vector<std::string>& protected_paths = {});

// An output written in pieces (decisions as the trials run): the pieces go to a
// temporary file beside the target (or straight into a device or FIFO) and reach the
// target at commit(). Destroyed without commit(), the temporary file is removed and the
// target is left as it was.
class OutputFile {
 public:
  OutputFile() = default;
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;
  ~OutputFile();

  [[nodiscard]] Result<void> open(const std::string& path,
                                  const std::vector<std::string>& protected_paths = {});
  [[nodiscard]] bool is_open() const { return fd_ >= 0; }
  [[nodiscard]] Result<void> write(std::string_view bytes);
  // fsync, rename over the target, fsync its folder (regular files).
  [[nodiscard]] Result<void> commit();
  [[nodiscard]] const std::string& path() const { return target_.path; }

 private:
  void discard();
  OutputTarget target_;
  std::string requested_;  // the path as given, for messages
  std::string temp_;       // empty when writing through
  int fd_ = -1;
};

// `name` made safe as one component of a file name: letters, digits, '.', '_' and '-'
// kept, every other byte '_', no leading '.' or '-', at most 64 bytes, never empty
// (issue 26: a scenario's name went unsanitised into a file path).
[[nodiscard]] std::string safe_file_name(const std::string& name);

// The paths of an SQLite database that no output may replace: the file, its -wal,
// -shm and -journal, and the store's .lock.
[[nodiscard]] std::vector<std::string> database_paths(const std::string& db_path);

}  // namespace cdemo::util
