#pragma once

#include <CLI/CLI.hpp>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>
#include <type_traits>

#include "cdemo/util/settings_file.hpp"

// Range checks for numeric flags. CLI11 2.1 parses "-1" into an unsigned option as
// 18446744073709551615 and CLI::Range then compares the wrapped value, so these parse
// the text themselves (std::from_chars refuses a sign for unsigned types, and "nan",
// "inf" and values out of the type's range for all) before the option is set.
// Header-only: every program links CLI11, the util library does not.
namespace cdemo::util {

template <typename T>
[[nodiscard]] CLI::Validator in_range(T min, T max) {
  static_assert(std::is_arithmetic_v<T>);
  const auto show = [](T v) {
    std::ostringstream out;
    out << +v;  // + so that a char-sized type prints as a number
    return out.str();
  };
  const std::string range = "[" + show(min) + ", " + show(max) + "]";
  const std::string kind = std::is_integral_v<T> ? "an integer" : "a number";
  auto check = [min, max, range, kind](std::string& text) -> std::string {
    T value{};
    const char* begin = text.data();
    const char* end = text.data() + text.size();
    if (std::is_floating_point_v<T> && begin != end && *begin == '+') ++begin;
    const auto [ptr, ec] = std::from_chars(begin, end, value);
    bool ok = !text.empty() && ec == std::errc() && ptr == end;
    if constexpr (std::is_floating_point_v<T>) {
      ok = ok && std::isfinite(value) && std::fpclassify(value) != FP_SUBNORMAL;
    }
    if (!ok || value < min || value > max) {
      return "must be " + kind + " in " + range + ", got '" + text.substr(0, 40) + "'";
    }
    return {};
  };
  return CLI::Validator(check, kind + " in " + range, "in_range");
}

// The keys a --settings file may hold: the long names of the program's options, and
// in a [section] those of the subcommand it names.
[[nodiscard]] inline SettingsKeys settings_keys(const CLI::App& app) {
  SettingsKeys keys;
  for (const CLI::Option* o : app.get_options()) {
    for (const auto& name : o->get_lnames()) keys.top.insert(name);
  }
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; })) {
    auto& section = keys.sections[sub->get_name()];
    for (const CLI::Option* o : sub->get_options()) {
      for (const auto& name : o->get_lnames()) section.insert(name);
    }
  }
  return keys;
}

// The --settings file named on the command line ("--settings F" or "--settings=F"),
// checked BEFORE CLI11 reads it: it holds no key the program does not know, no binary
// and no line that is not a setting, and it is a regular file (CLI11 would block for
// ever on a FIFO). CLI11 itself ignores unknown keys (util/settings_file.hpp).
[[nodiscard]] inline Result<void> check_settings(const CLI::App& app, int argc,
                                                 const char* const* argv) {
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    std::string path;
    if (arg == "--settings" && i + 1 < argc) {
      path = argv[i + 1];
    } else if (arg.rfind("--settings=", 0) == 0) {
      path = arg.substr(11);
    } else {
      continue;
    }
    if (auto checked = check_settings_file(path, settings_keys(app)); !checked) return checked;
  }
  return ok_result();
}

// check_settings for a main, before CLI11_PARSE: 0 when the settings are fine, else
// prints the error on stderr and returns the usage exit code, 2.
[[nodiscard]] inline int refuse_bad_settings(const CLI::App& app, int argc,
                                             const char* const* argv) {
  auto checked = check_settings(app, argc, argv);
  if (checked) return 0;
  std::string name = argc > 0 ? argv[0] : "";
  name = name.substr(name.find_last_of('/') + 1);
  std::fprintf(stderr, "%s: --settings: %s\n", name.c_str(), checked.error().message.c_str());
  return 2;
}

// DDS domain ids Fast DDS accepts with its default port mapping.
inline constexpr int kMaxDomainId = 232;

}  // namespace cdemo::util
