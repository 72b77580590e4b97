#include "cdemo/formats/input.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <optional>
#include <set>
#include <vector>

namespace cdemo::formats {
namespace {

// The offset of the quote that closes the JSON string opened at `open` (text.size()
// when it never closes).
std::size_t string_end(std::string_view text, std::size_t open) {
  for (std::size_t i = open + 1; i < text.size(); ++i) {
    if (text[i] == '\\') {
      ++i;
    } else if (text[i] == '"') {
      return i;
    }
  }
  return text.size();
}

// Walks the brackets of JSON text outside strings, calling on_open(offset, depth) for
// each container opened. Stops early when on_open returns false.
template <typename OnOpen>
void scan_json_brackets(std::string_view text, OnOpen on_open) {
  std::size_t depth = 0;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (c == '"') {
      i = string_end(text, i);
    } else if (c == '[' || c == '{') {
      ++depth;
      if (!on_open(i, depth)) return;
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
}

// The offset of the n-th (1-based) object key of `text`: a string followed by ':'.
std::size_t nth_key_offset(std::string_view text, std::size_t n) {
  std::size_t seen = 0;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] != '"') continue;
    const std::size_t start = i;
    i = string_end(text, i);
    const auto next = text.find_first_not_of(" \t\r\n", i + 1);
    if (next != std::string_view::npos && text[next] == ':' && ++seen == n) return start;
  }
  return text.size();
}

// The key whose value starts at `offset` ("goal_dist"), or holds it in an array
// ("slot_dist"); "" when there is none. Strings with brackets inside may mislead it,
// which only makes the message less precise.
std::string field_at(std::string_view text, std::size_t offset) {
  std::size_t i = std::min(offset, text.size());
  int nesting = 0;
  while (i > 0) {
    const char c = text[--i];
    if (c == ']' || c == '}') ++nesting;
    if ((c == '[' || c == '{') && nesting > 0) --nesting;
    if (nesting > 0 || c == ' ' || c == '\t' || c == '\n' || c == '\r') continue;
    if (c == ':') {
      const auto close = text.rfind('"', i);
      const auto open = close == std::string_view::npos || close == 0 ? std::string_view::npos
                                                                      : text.rfind('"', close - 1);
      if (open == std::string_view::npos) return "";
      return std::string(text.substr(open + 1, close - open - 1));
    }
    if (c == '{') return "";
  }
  return "";
}

// nlohmann's parser with a callback that finds the first key repeated in one object
// (nlohmann keeps the last value silently; issue 26).
struct DuplicateKey {
  std::string key;
  std::size_t index = 0;  // which key of the text, 1-based
};

}  // namespace

TextPosition position_at(std::string_view text, std::size_t offset) {
  offset = std::min(offset, text.size());
  TextPosition position;
  const std::string_view before = text.substr(0, offset);
  position.line = 1 + static_cast<std::size_t>(std::count(before.begin(), before.end(), '\n'));
  const auto last_newline = before.rfind('\n');
  position.column = last_newline == std::string_view::npos ? offset + 1 : offset - last_newline;
  return position;
}

std::string describe_position(const std::string& origin, TextPosition position) {
  return origin + ":" + std::to_string(position.line) + ":" + std::to_string(position.column);
}

Result<std::string> read_input_file(const std::string& path, const InputLimits& limits) {
  struct stat info {};
  if (::stat(path.c_str(), &info) != 0) {
    return Error{path + ": cannot open for reading: " + std::strerror(errno)};
  }
  if (S_ISDIR(info.st_mode)) return Error{path + ": is a directory"};
  // A FIFO with no writer would block for ever, and a device has no end (issue 26: a
  // FIFO as the import file or --scenario hung).
  if (!S_ISREG(info.st_mode)) {
    return Error{path + ": is not a regular file (" +
                 (S_ISFIFO(info.st_mode)   ? std::string("a FIFO")
                  : S_ISCHR(info.st_mode)  ? std::string("a character device")
                  : S_ISSOCK(info.st_mode) ? std::string("a socket")
                                           : std::string("a special file")) +
                 "); inputs are read from regular files only"};
  }
  if (S_ISREG(info.st_mode) && static_cast<std::uint64_t>(info.st_size) > limits.max_bytes) {
    return Error{path + ": " + std::to_string(info.st_size) + " bytes, more than the limit of " +
                 std::to_string(limits.max_bytes)};
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{path + ": cannot open for reading"};
  std::string text;
  // Read in chunks up to the limit: a pipe or a device has no size to check first.
  std::string chunk(std::size_t{1} << 16U, '\0');
  while (in) {
    in.read(chunk.data(), static_cast<std::streamsize>(chunk.size()));
    text.append(chunk.data(), static_cast<std::size_t>(in.gcount()));
    if (text.size() > limits.max_bytes) {
      return Error{path + ": more than the limit of " + std::to_string(limits.max_bytes) +
                   " bytes"};
    }
  }
  if (in.bad()) return Error{path + ": read failed"};
  return text;
}

Result<void> check_json_depth(std::string_view text, const std::string& origin,
                              std::size_t max_depth) {
  std::size_t too_deep_at = std::string_view::npos;
  scan_json_brackets(text, [&](std::size_t offset, std::size_t depth) {
    if (depth <= max_depth) return true;
    too_deep_at = offset;
    return false;
  });
  if (too_deep_at == std::string_view::npos) return ok_result();
  return Error{describe_position(origin, position_at(text, too_deep_at)) + ": nested deeper than " +
               std::to_string(max_depth) + " levels"};
}

std::vector<std::size_t> json_container_offsets(std::string_view text, std::size_t depth) {
  std::vector<std::size_t> offsets;
  scan_json_brackets(text, [&](std::size_t offset, std::size_t at) {
    if (at == depth) offsets.push_back(offset);
    return true;
  });
  return offsets;
}

Result<nlohmann::json> parse_json_text(std::string_view text, const std::string& origin,
                                       const InputLimits& limits, std::size_t first_line) {
  const auto where = [&](std::size_t offset) {
    TextPosition position = position_at(text, offset);
    position.line += first_line - 1;
    return describe_position(origin, position);
  };
  if (text.size() > limits.max_bytes) {
    // With the line (a JSON Lines file's line over the limit named no line: issue 26).
    return Error{where(0) + ": " + std::to_string(text.size()) + " bytes, more than the limit of " +
                 std::to_string(limits.max_bytes)};
  }
  std::size_t too_deep_at = std::string_view::npos;
  scan_json_brackets(text, [&](std::size_t offset, std::size_t depth) {
    if (depth <= limits.max_depth) return true;
    too_deep_at = offset;
    return false;
  });
  if (too_deep_at != std::string_view::npos) {
    return Error{where(too_deep_at) + ": nested deeper than " + std::to_string(limits.max_depth) +
                 " levels"};
  }
  std::vector<std::set<std::string>> open_objects;
  std::size_t keys_seen = 0;
  std::optional<DuplicateKey> duplicate;
  const nlohmann::json::parser_callback_t find_duplicates =
      [&](int /*depth*/, nlohmann::json::parse_event_t event, nlohmann::json& parsed) {
        using Event = nlohmann::json::parse_event_t;
        if (event == Event::object_start) {
          open_objects.emplace_back();
        } else if (event == Event::object_end && !open_objects.empty()) {
          open_objects.pop_back();
        } else if (event == Event::key && !open_objects.empty()) {
          ++keys_seen;
          if (!open_objects.back().insert(parsed.get<std::string>()).second && !duplicate) {
            duplicate = DuplicateKey{parsed.get<std::string>(), keys_seen};
          }
        }
        return true;
      };
  try {
    auto parsed = nlohmann::json::parse(text, find_duplicates);
    if (duplicate) {
      return Error{where(nth_key_offset(text, duplicate->index)) + ": duplicate key '" +
                   duplicate->key.substr(0, 64) + "'"};
    }
    return parsed;
  } catch (const nlohmann::json::out_of_range& e) {
    // "number overflow parsing '1e999'": the parser gives no position, so the number is
    // found in the text, with the field it belongs to.
    std::string what = e.what();
    const auto quote = what.find('\'');
    const auto end = what.rfind('\'');
    if (quote != std::string::npos && end > quote + 1) {
      const std::string token = what.substr(quote + 1, end - quote - 1);
      const auto at = text.find(token);
      if (at != std::string_view::npos) {
        const std::string field = field_at(text, at);
        return Error{where(at) + ": " + (field.empty() ? "" : field + ": ") + "the number " +
                     token.substr(0, 40) + " is out of range"};
      }
    }
    return Error{where(0) + ": not valid JSON: " + what};
  } catch (const nlohmann::json::parse_error& e) {
    // e.byte is 1-based: the character at which the parser gave up.
    const std::size_t offset = e.byte > 0 ? e.byte - 1 : 0;
    std::string what = e.what();
    // "[json.exception.parse_error.101] parse error at line 1, column 2: syntax error ..."
    if (const auto colon = what.find(": "); colon != std::string::npos) what.erase(0, colon + 2);
    if (what.size() > 200) what = what.substr(0, 200) + "...";
    return Error{where(offset) + ": not valid JSON: " + what};
  } catch (const nlohmann::json::exception& e) {
    return Error{origin + ": not valid JSON: " + e.what()};
  }
}

Result<nlohmann::json> parse_json_file(const std::string& path, const InputLimits& limits) {
  auto text = read_input_file(path, limits);
  if (!text) return text.error();
  return parse_json_text(text.value(), path, limits);
}

std::string short_dump(const nlohmann::json& value, std::size_t max_chars) {
  if (value.is_array()) return "an array of " + std::to_string(value.size());
  if (value.is_object()) return "an object of " + std::to_string(value.size()) + " keys";
  if (value.is_discarded()) return "nothing";
  std::string text = value.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  if (text.size() > max_chars) text = text.substr(0, max_chars) + "...";
  return text;
}

}  // namespace cdemo::formats
