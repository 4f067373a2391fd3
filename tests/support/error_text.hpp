// A Result's or a Status's error message, "" when it holds a value: lets a test compare what
// an API says with EXPECT_EQ / find as it would a string, and print it when an ok() check fails.
#pragma once

#include <string>

#include "common/result.hpp"

namespace commap::test {

template <typename T>
std::string error_text(const Result<T>& r) {
  return r.ok() ? std::string() : r.error().message;
}

}  // namespace commap::test
