#pragma once

#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <variant>

namespace cdemo {

// An error that says what was wrong and where.
struct Error {
  std::string message;
};

// Expected-style result: a value or an Error, and it cannot be silently dropped.
template <typename T>
class [[nodiscard]] Result {
 public:
  Result(T value) : storage_(std::move(value)) {}      // NOLINT(google-explicit-constructor)
  Result(Error error) : storage_(std::move(error)) {}  // NOLINT(google-explicit-constructor)

  [[nodiscard]] bool ok() const { return std::holds_alternative<T>(storage_); }
  explicit operator bool() const { return ok(); }

  [[nodiscard]] const T& value() const& {
    check();
    return std::get<T>(storage_);
  }
  [[nodiscard]] T& value() & {
    check();
    return std::get<T>(storage_);
  }
  [[nodiscard]] T&& value() && {
    check();
    return std::get<T>(std::move(storage_));
  }
  // std::get throws std::bad_variant_access on a value: defined, if terse.
  [[nodiscard]] const Error& error() const { return std::get<Error>(storage_); }

 private:
  void check() const {
    if (!ok()) throw std::logic_error("Result::value() on error: " + error().message);
  }
  std::variant<T, Error> storage_;
};

template <>
class [[nodiscard]] Result<void> {
 public:
  Result() = default;
  Result(Error error) : error_(std::move(error)) {}  // NOLINT(google-explicit-constructor)

  [[nodiscard]] bool ok() const { return !error_.has_value(); }
  explicit operator bool() const { return ok(); }
  // On success there is no error: a logic error, not undefined behaviour (issue 26).
  [[nodiscard]] const Error& error() const {
    if (!error_) throw std::logic_error("Result<void>::error() on success");
    return *error_;
  }

 private:
  std::optional<Error> error_;
};

inline Result<void> ok_result() { return {}; }

}  // namespace cdemo
