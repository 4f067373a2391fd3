// A value or an error from a small fixed set: the project's Result<T> convention (ok(), value(),
// error(); common/result.hpp) for code that must not allocate. Result's Error holds a
// std::string, and the 50 Hz loop allocates nothing after its initialisation (proved by the heap
// tripwire, tests/support/heap_tripwire.hpp), so what runs there (the wire's encode and decode)
// says its error as an enum E, which has a `const char* to_string(E)` for the messages.
#pragma once

#include <utility>
#include <variant>

namespace commap {

template <typename T, typename E>
class [[nodiscard]] FixedResult {
 public:
  FixedResult(T value) : v_(std::in_place_index<0>, std::move(value)) {}  // NOLINT: implicit, as Result
  FixedResult(E error) : v_(std::in_place_index<1>, error) {}             // NOLINT

  bool ok() const { return v_.index() == 0; }
  explicit operator bool() const { return ok(); }
  // Only when ok().
  T& value() & { return std::get<0>(v_); }
  const T& value() const& { return std::get<0>(v_); }
  T&& value() && { return std::get<0>(std::move(v_)); }
  // Only when !ok().
  E error() const { return std::get<1>(v_); }

 private:
  std::variant<T, E> v_;
};

}  // namespace commap
