// A fixed-capacity error message, for code that must not allocate once it runs: the planners'
// jobs on the robot (PM, RM and its min-max assignment), which the tests prove allocation-free
// with tests/support/heap_tripwire.hpp, bad input included. Error (result.hpp), the one error
// convention, holds a std::string, so making one allocates; such code sets a FixedError in its
// result instead (printf-style, into its own buffer) and the caller turns it into an Error with
// to_error() where allocation is allowed (a tool, a test, initialisation).
#pragma once

#include <array>
#include <cstdarg>
#include <cstddef>
#include <cstdio>
#include <string>
#include <string_view>

#include "common/result.hpp"

namespace commap {

class FixedError {
 public:
  // Characters kept, the terminating NUL included; a longer message is cut at kCapacity - 1.
  static constexpr std::size_t kCapacity = 128;

  // Replaces the message (printf formatting, checked by the compiler).
  [[gnu::format(printf, 2, 3)]] void set(const char* format, ...) {
    va_list args;
    va_start(args, format);
    std::vsnprintf(text_.data(), text_.size(), format, args);
    va_end(args);
  }
  void clear() { text_[0] = '\0'; }

  bool empty() const { return text_[0] == '\0'; }
  const char* c_str() const { return text_.data(); }
  std::string_view view() const { return text_.data(); }
  // The message as the project's Error (allocates).
  Error to_error() const { return Error{std::string(view())}; }

 private:
  std::array<char, kCapacity> text_{};
};

}  // namespace commap
