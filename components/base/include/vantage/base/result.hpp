#pragma once
// Results for operations that can fail for reasons a person must act on (I/O, devices,
// configuration, files). Each subsystem defines its own error-code enum; the message says what
// is wrong and where (file, line, key, port).

#include <expected>
#include <string>
#include <utility>

#include <fmt/format.h>

namespace vantage {

template <typename Code>
struct Failure {
  Code code;
  std::string message;
};

template <typename T, typename Code>
using Result = std::expected<T, Failure<Code>>;

/// Builds the error side of a Result: `return fail(ConfigError::UnknownKey, "{}:{}: ...", ...)`.
template <typename Code, typename... Args>
std::unexpected<Failure<Code>> fail(Code code, fmt::format_string<Args...> format, Args&&... args) {
  return std::unexpected(Failure<Code>{code, fmt::format(format, std::forward<Args>(args)...)});
}

/// Re-labels a failure from another subsystem, keeping its message.
template <typename Code, typename Other>
std::unexpected<Failure<Code>> fail_from(Code code, const Failure<Other>& other) {
  return std::unexpected(Failure<Code>{code, other.message});
}

}  // namespace vantage
