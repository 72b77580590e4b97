#pragma once

#include <CLI/CLI.hpp>
#include <charconv>
#include <cmath>
#include <sstream>
#include <string>
#include <type_traits>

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

// DDS domain ids Fast DDS accepts with its default port mapping.
inline constexpr int kMaxDomainId = 232;

}  // namespace cdemo::util
