#include "cdemo/util/settings_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <string_view>
#include <vector>

namespace cdemo::util {
namespace {

constexpr std::size_t kMaxSettingsBytes = 1U << 20;

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r'))
    s.remove_suffix(1);
  return s;
}

// Regular files only, bounded: a FIFO would block the program for ever.
Result<std::string> read_settings(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK | O_NOCTTY);
  if (fd < 0) return Error{path + ": cannot open the settings file: " + std::strerror(errno)};
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    return Error{path + ": the settings file is not a regular file"};
  }
  if (static_cast<std::size_t>(st.st_size) > kMaxSettingsBytes) {
    ::close(fd);
    return Error{path + ": the settings file is over 1 MiB"};
  }
  std::string text(static_cast<std::size_t>(st.st_size), '\0');
  std::size_t got = 0;
  while (got < text.size()) {
    const auto n = ::read(fd, text.data() + got, text.size() - got);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    got += static_cast<std::size_t>(n);
  }
  ::close(fd);
  text.resize(got);
  return text;
}

// The known key closest to `key` by edit distance, if close enough to be a typo.
std::string nearest(const std::string& key, const std::set<std::string>& known) {
  std::string best;
  std::size_t best_distance = 3;
  for (const auto& k : known) {
    std::vector<std::size_t> row(k.size() + 1);
    for (std::size_t j = 0; j <= k.size(); ++j) row[j] = j;
    for (std::size_t i = 1; i <= key.size(); ++i) {
      std::size_t diagonal = row[0];
      row[0] = i;
      for (std::size_t j = 1; j <= k.size(); ++j) {
        const std::size_t up = row[j];
        row[j] =
            std::min({row[j] + 1, row[j - 1] + 1, diagonal + (key[i - 1] == k[j - 1] ? 0 : 1)});
        diagonal = up;
      }
    }
    if (row[k.size()] < best_distance) {
      best_distance = row[k.size()];
      best = k;
    }
  }
  return best;
}

// A byte that has no place in a text settings file: NUL and the C0 controls but tab
// and line ends.
bool is_binary(std::string_view line) {
  return std::any_of(line.begin(), line.end(), [](char c) {
    const auto u = static_cast<unsigned char>(c);
    return u < 0x20 && c != '\t' && c != '\r';
  });
}

}  // namespace

Result<void> check_settings_file(const std::string& path, const SettingsKeys& keys) {
  auto text = read_settings(path);
  if (!text) return text.error();
  const std::set<std::string>* section = &keys.top;
  std::string section_name;
  std::size_t number = 0;
  std::size_t start = 0;
  bool in_array = false;  // a TOML array continued over lines
  const std::string& all = text.value();
  while (start <= all.size()) {
    const auto end = std::min(all.find('\n', start), all.size());
    const std::string_view raw(all.data() + start, end - start);
    start = end + 1;
    ++number;
    const std::string where = path + ":" + std::to_string(number) + ": ";
    if (is_binary(raw)) return Error{where + "a control character (binary or garbage file?)"};
    const std::string_view line = trim(raw);
    if (in_array) {
      in_array = line.empty() || line.back() != ']';
      continue;
    }
    if (line.empty() || line.front() == '#' || line.front() == ';') continue;
    if (line.front() == '[') {
      if (line.back() != ']') return Error{where + "a section header without its ']'"};
      section_name = std::string(trim(line.substr(1, line.size() - 2)));
      if (section_name == "default" || section_name.empty()) {
        section = &keys.top;
      } else if (auto it = keys.sections.find(section_name); it != keys.sections.end()) {
        section = &it->second;
      } else {
        return Error{where + "unknown section [" + section_name + "] (no such subcommand)"};
      }
      continue;
    }
    const auto equals = line.find_first_of("=:");
    if (equals == std::string_view::npos) {
      return Error{where + "not 'key = value': '" + std::string(line.substr(0, 40)) + "'"};
    }
    const std::string key(trim(line.substr(0, equals)));
    const std::string_view value = trim(line.substr(equals + 1));
    if (key.empty()) return Error{where + "a value without a key"};
    in_array = !value.empty() && value.front() == '[' && value.back() != ']';
    if (section->count(key) != 0 || (section != &keys.top && keys.top.count(key) != 0)) continue;
    std::string message = where + "unknown key '" + key + "'";
    if (!section_name.empty() && section != &keys.top) message += " in [" + section_name + "]";
    if (const auto guess = nearest(key, *section); !guess.empty()) {
      message += " (did you mean '" + guess + "'?)";
    }
    return Error{message};
  }
  return ok_result();
}

}  // namespace cdemo::util
