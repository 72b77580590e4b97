#include "cdemo/formats/input.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>

namespace cdemo::formats {
namespace {

// Walks the brackets of JSON text outside strings, calling on_open(offset, depth) for
// each container opened. Stops early when on_open returns false.
template <typename OnOpen>
void scan_json_brackets(std::string_view text, OnOpen on_open) {
  std::size_t depth = 0;
  bool in_string = false;
  bool escaped = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (escaped) {
        escaped = false;
      } else if (c == '\\') {
        escaped = true;
      } else if (c == '"') {
        in_string = false;
      }
      continue;
    }
    if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      ++depth;
      if (!on_open(i, depth)) return;
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
}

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
    return Error{origin + ": " + std::to_string(text.size()) + " bytes, more than the limit of " +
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
  try {
    return nlohmann::json::parse(text);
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
