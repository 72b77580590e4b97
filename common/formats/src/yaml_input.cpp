#include "cdemo/formats/yaml_input.hpp"

#include <charconv>
#include <cmath>
#include <map>
#include <vector>

namespace cdemo::formats {
namespace {

// Most nodes a configuration or scenario may have after aliases are expanded (a real
// one has under a hundred). It also ends the walk of an alias that contains itself
// (`b: &b [*b]`, which yaml-cpp accepts): found by store_fuzz_yaml, which timed out in
// a walk of 100,000.
constexpr std::size_t kMaxYamlNodes = 10000;

// Block nesting of one line: the indentation levels open above it plus the compact
// "- " and "? " indicators that open a collection on the same line.
class BlockDepth {
 public:
  std::size_t line_depth(std::string_view line) {
    std::size_t indent = 0;
    while (indent < line.size() && line[indent] == ' ') ++indent;
    if (indent == line.size() || line[indent] == '#') return indents_.size();
    while (!indents_.empty() && indents_.back() > indent) indents_.pop_back();
    if (indents_.empty() || indents_.back() < indent) indents_.push_back(indent);
    std::size_t compact = 0;
    for (std::size_t i = indent; i + 1 < line.size(); i += 2) {
      const bool indicator = line[i] == '-' || line[i] == '?' || line[i] == ':';
      if (!indicator || (line[i + 1] != ' ' && line[i + 1] != '\t')) break;
      ++compact;
      while (i + 2 < line.size() && (line[i + 2] == ' ' || line[i + 2] == '\t')) ++i;
    }
    return indents_.size() + compact;
  }

 private:
  std::vector<std::size_t> indents_;
};

// Flow brackets, counted everywhere: in quotes and comments too. Telling YAML's quoted
// scalars apart without parsing is not reliable (a quote mid-scalar is text), and a
// scanner that misjudges one could be made to under-count; counting every bracket only
// ever over-counts, which a real configuration (a few brackets) never notices. A closing
// bracket inside a string can still make the depth look lower than it is, so the total
// number of brackets is bounded too: that bounds yaml-cpp's recursion whatever the text.
struct FlowDepth {
  std::size_t depth = 0;
  std::size_t opened = 0;

  // Returns the deepest level reached on the line and where.
  std::pair<std::size_t, std::size_t> scan(std::string_view line) {
    std::size_t deepest = depth;
    std::size_t where = 0;
    for (std::size_t i = 0; i < line.size(); ++i) {
      const char c = line[i];
      if (c == '[' || c == '{') {
        ++opened;
        if (++depth > deepest) {
          deepest = depth;
          where = i;
        }
      } else if ((c == ']' || c == '}') && depth > 0) {
        --depth;
      }
    }
    return {deepest, where};
  }
};

// Most brackets a YAML text may hold (see FlowDepth).
constexpr std::size_t kMaxYamlBrackets = 1024;

// Walks the tree without recursion, refusing duplicate keys and runaway alias trees.
Result<void> check_tree(const YAML::Node& root, const std::string& origin) {
  std::vector<YAML::Node> pending{root};
  std::size_t visited = 0;
  while (!pending.empty()) {
    const YAML::Node node = pending.back();
    pending.pop_back();
    if (++visited > kMaxYamlNodes) {
      return Error{yaml_where(origin, node) + ": more than " + std::to_string(kMaxYamlNodes) +
                   " nodes (aliases?)"};
    }
    if (node.IsSequence()) {
      for (const auto& item : node) pending.push_back(item);
    } else if (node.IsMap()) {
      std::map<std::string, YAML::Mark> seen;
      for (const auto& item : node) {
        // Not YAML::Dump: it recurses, and forever into an alias that contains itself.
        const std::string key = item.first.IsScalar()     ? item.first.Scalar()
                                : item.first.IsMap()      ? std::string("(a mapping)")
                                : item.first.IsSequence() ? std::string("(a list)")
                                                          : std::string("(nothing)");
        // A list or mapping as a key is legal YAML that no cdemo file uses; it gave
        // "bad conversion" further on (issue 26).
        if (!item.first.IsScalar()) {
          return Error{yaml_where(origin, item.first) + ": a key must be a plain name, not " + key};
        }
        if (const auto [it, fresh] = seen.emplace(key, item.first.Mark()); !fresh) {
          return Error{yaml_where(origin, item.first) + ": duplicate key '" + key.substr(0, 64) +
                       "' (first at line " + std::to_string(it->second.line + 1) + ")"};
        }
        pending.push_back(item.first);
        pending.push_back(item.second);
      }
    }
  }
  return ok_result();
}

// A quoted scalar must end on the line it starts on. Multi-line quoted scalars are
// legal YAML, but no cdemo file needs one, and an unterminated quote swallowed the rest
// of the file: the error was then about a later key being missing ("attacker:
// missing", issue 26). Block scalars (| and >) are skipped by their indentation.
Result<void> check_yaml_quotes(std::string_view text, const std::string& origin) {
  std::size_t line_start = 0;
  std::size_t block_indent = std::string_view::npos;  // inside a block scalar deeper than this
  while (line_start <= text.size()) {
    auto line_end = text.find('\n', line_start);
    if (line_end == std::string_view::npos) line_end = text.size();
    const std::string_view line = text.substr(line_start, line_end - line_start);
    const auto first = line.find_first_not_of(" \t\r");
    const std::size_t indent = first == std::string_view::npos ? 0 : first;
    if (block_indent != std::string_view::npos) {
      if (first == std::string_view::npos || indent > block_indent) {
        line_start = line_end + 1;
        continue;
      }
      block_indent = std::string_view::npos;
    }
    char previous = ' ';
    char last = ' ';
    for (std::size_t i = 0; i < line.size(); ++i) {
      const char c = line[i];
      if (c == '#' && (i == 0 || line[i - 1] == ' ' || line[i - 1] == '\t')) break;
      const bool starts_scalar = previous == ' ' || previous == ':' || previous == '-' ||
                                 previous == '[' || previous == '{' || previous == ',' ||
                                 previous == '?';
      if ((c == '"' || c == '\'') && starts_scalar) {
        std::size_t j = i + 1;
        bool closed = false;
        for (; j < line.size(); ++j) {
          if (c == '"' && line[j] == '\\') {
            ++j;
          } else if (line[j] == c) {
            if (c == '\'' && j + 1 < line.size() && line[j + 1] == '\'') {
              ++j;  // '' is a quote inside a single-quoted scalar
            } else {
              closed = true;
              break;
            }
          }
        }
        if (!closed) {
          return Error{describe_position(origin, position_at(text, line_start + i)) +
                       ": a quoted string that does not end on its line (a missing " +
                       std::string(1, c) + "?)"};
        }
        i = j;
        previous = c;
        last = c;
        continue;
      }
      // Only the non-blank run before a quote matters (a plain scalar's apostrophe is
      // not a quote): reset at blanks.
      if (c != ' ' && c != '\t' && c != '\r') last = c;
      previous = (c == ' ' || c == '\t') ? ' ' : c;
    }
    // "key: |" or "key: >-": a block scalar follows, more indented.
    if (last == '|' || last == '>' ||
        ((last == '-' || last == '+') && line.find_last_of("|>") != std::string_view::npos &&
         line.find_last_of("|>") + 3 > line.find_last_not_of(" \t\r") + 1)) {
      block_indent = indent;
    }
    line_start = line_end + 1;
  }
  return ok_result();
}

// One document per file: YAML::Load reads the first and ignores a second (issue 26). Told
// from the text, not with YAML::LoadAll: LoadAll on fuzzed input grew the fuzzer past
// 1 GB (store_fuzz_yaml_run ran out of memory). A document marker is "---" or "..." at
// the start of a line, alone or followed by a blank; a "---" before any content starts
// the first document, and a "..." ends it.
Result<void> check_single_document(std::string_view text, const std::string& origin) {
  bool content = false;  // the first document has begun (content or its "---")
  bool ended = false;    // a "..." closed it
  std::size_t line_start = 0;
  while (line_start < text.size()) {
    auto line_end = text.find('\n', line_start);
    if (line_end == std::string_view::npos) line_end = text.size();
    const std::string_view line = text.substr(line_start, line_end - line_start);
    const auto is_marker = [&line](std::string_view marker) {
      return line.substr(0, 3) == marker &&
             (line.size() == 3 || line[3] == ' ' || line[3] == '\t' || line[3] == '\r');
    };
    const auto first = line.find_first_not_of(" \t\r");
    const bool blank = first == std::string_view::npos || line[first] == '#';
    const bool directive = !line.empty() && line[0] == '%';
    if (is_marker("---")) {
      if (content) {
        return Error{describe_position(origin, position_at(text, line_start)) +
                     ": a second YAML document (a file holds one; remove the '---' or split "
                     "the file)"};
      }
      content = true;
    } else if (is_marker("...")) {
      ended = content;
    } else if (!blank && !directive) {
      if (ended) {
        return Error{describe_position(origin, position_at(text, line_start)) +
                     ": a second YAML document after '...' (a file holds one)"};
      }
      content = true;
    }
    line_start = line_end + 1;
  }
  return ok_result();
}

}  // namespace

Result<void> check_yaml_depth(std::string_view text, const std::string& origin,
                              std::size_t max_depth) {
  BlockDepth block;
  FlowDepth flow;
  std::size_t line_start = 0;
  while (line_start <= text.size()) {
    auto line_end = text.find('\n', line_start);
    if (line_end == std::string_view::npos) line_end = text.size();
    const std::string_view line = text.substr(line_start, line_end - line_start);
    // Counted on every line, also inside flow collections and quoted scalars, where it
    // opens nothing: the bracket count cannot tell those apart reliably, and
    // over-counting is safe.
    const std::size_t block_depth = block.line_depth(line);
    const auto [flow_depth, where] = flow.scan(line);
    if (block_depth + flow_depth > max_depth) {
      return Error{describe_position(origin, position_at(text, line_start + where)) +
                   ": nested deeper than " + std::to_string(max_depth) + " levels"};
    }
    if (flow.opened > kMaxYamlBrackets) {
      return Error{describe_position(origin, position_at(text, line_start)) + ": more than " +
                   std::to_string(kMaxYamlBrackets) + " brackets"};
    }
    line_start = line_end + 1;
  }
  return ok_result();
}

std::string yaml_where(const std::string& origin, const YAML::Node& node) {
  YAML::Mark mark = YAML::Mark::null_mark();
  try {
    mark = node.Mark();
  } catch (const YAML::Exception&) {
    // A node looked up but absent has no mark.
  }
  if (mark.is_null()) return origin;
  return origin + ":" + std::to_string(mark.line + 1) + ":" + std::to_string(mark.column + 1);
}

Result<YAML::Node> parse_yaml_text(std::string_view text, const std::string& origin,
                                   const InputLimits& limits) {
  if (text.size() > limits.max_bytes) {
    return Error{origin + ": " + std::to_string(text.size()) + " bytes, more than the limit of " +
                 std::to_string(limits.max_bytes)};
  }
  if (auto depth = check_yaml_depth(text, origin, limits.max_depth); !depth) return depth.error();
  if (auto quotes = check_yaml_quotes(text, origin); !quotes) return quotes.error();
  if (auto single = check_single_document(text, origin); !single) return single.error();
  YAML::Node root;
  try {
    root = YAML::Load(std::string(text));
  } catch (const YAML::Exception& e) {
    return Error{origin + ":" + std::to_string(e.mark.line + 1) + ":" +
                 std::to_string(e.mark.column + 1) + ": not valid YAML: " + e.msg};
  }
  if (auto tree = check_tree(root, origin); !tree) return tree.error();
  return root;
}

Result<YAML::Node> parse_yaml_file(const std::string& path, const InputLimits& limits) {
  auto text = read_input_file(path, limits);
  if (!text) return text.error();
  return parse_yaml_text(text.value(), path, limits);
}

Result<double> yaml_number(const YAML::Node& node) {
  if (!node.IsScalar()) return Error{"must be a number"};
  const std::string& text = node.Scalar();
  const char* begin = text.data();
  const char* end = text.data() + text.size();
  if (begin != end && *begin == '+') ++begin;
  double value = 0.0;
  const auto [ptr, ec] = std::from_chars(begin, end, value);
  const std::string shown = "'" + text.substr(0, 64) + (text.size() > 64 ? "...'" : "'");
  if (text.empty() || ptr != end || (ec != std::errc() && ec != std::errc::result_out_of_range)) {
    return Error{"must be a number, got " + shown};
  }
  if (ec == std::errc::result_out_of_range || !std::isfinite(value) ||
      std::fpclassify(value) == FP_SUBNORMAL) {
    return Error{"must be a finite number of ordinary size, got " + shown};
  }
  return value;
}

}  // namespace cdemo::formats
