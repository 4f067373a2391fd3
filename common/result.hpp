// A value or an error message: the one error convention of every layer's APIs that read outside
// input (map files, images, readings, sockets). Bad input comes back as an Error naming the
// input and what is wrong, never as an exception or a crash.
#pragma once

#include <string>
#include <utility>
#include <variant>

namespace commap {

struct Error {
  std::string message;  // e.g. "maps/office.yaml: field 'resolution': must be > 0, got -1"
  // Whose mistake it is, which a program's exit status tells (README.md, "Exit codes"): a file
  // or value that is wrong (1, the default), or the command line's (2: an unknown environment
  // name, a bad --signal key=value). Set where a function knows its input came from an argument;
  // tools/lib/cli.hpp's exit_status reads it.
  enum class Kind { kBadInput, kUsage } kind = Kind::kBadInput;
};

template <typename T>
class [[nodiscard]] Result {
 public:
  Result(T value) : v_(std::move(value)) {}      // NOLINT: implicit by design, like std::expected
  Result(Error error) : v_(std::move(error)) {}  // NOLINT

  bool ok() const { return v_.index() == 0; }
  explicit operator bool() const { return ok(); }
  // Only when ok().
  T& value() & { return std::get<0>(v_); }
  const T& value() const& { return std::get<0>(v_); }
  T&& value() && { return std::get<0>(std::move(v_)); }
  // Only when !ok().
  const Error& error() const { return std::get<1>(v_); }

 private:
  std::variant<T, Error> v_;
};

// For operations that produce nothing but may fail.
struct Done {};
using Status = Result<Done>;

}  // namespace commap
