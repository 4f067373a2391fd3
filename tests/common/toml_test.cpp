// common/toml.hpp: toml++ 3.3's internal checks and its Unicode tables' unreachable branches
// come back as errors with a position, never an abort; valid TOML is read as toml++ reads it.
#include <gtest/gtest.h>

#include <string>

#include "common/toml.hpp"

namespace commap {
namespace {

std::string error_of(std::string_view text, bool with_position = true) {
  const auto r = parse_toml(text, "x.toml", with_position);
  return r.ok() ? std::string("(parsed)") : r.error().message;
}

TEST(Toml, ReadsValidToml) {
  const auto r = parse_toml("a = 1\r\n[t]\nb = [1,\n  2.5]  # c\ns = 'x'\n", "x.toml");
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r.value()["a"].value<std::int64_t>(), 1);
  EXPECT_EQ(r.value()["t"]["b"][1].value<double>(), 2.5);
  EXPECT_EQ(r.value()["t"]["s"].value<std::string>(), "x");
}

// Each of these aborts toml++ 3.3 when it is included bare (an assert(), or for U+FEDF a
// __builtin_unreachable).
TEST(Toml, InputsThatAbortTomlPlusPlusAreErrors) {
  EXPECT_EQ(error_of("[t]\n[(\n").rfind("x.toml:2:2: not valid TOML (toml++ cannot read it from here", 0), 0u)
      << error_of("[t]\n[(\n");
  EXPECT_EQ(error_of("x = [}").rfind("x.toml:1:6: not valid TOML (toml++ cannot read it from here", 0), 0u)
      << error_of("x = [}");
  EXPECT_EQ(error_of("# \xef\xbb\x9f\n"), "x.toml:1:3: byte 0xef not allowed: TOML files read by commap are plain ASCII text");
  EXPECT_EQ(error_of("a = \"\xef\xbb\x9f\"\n").rfind("x.toml:1:6: byte 0xef not allowed", 0), 0u);
  EXPECT_EQ(error_of("[\rs]\n").rfind("x.toml:1:2: byte 0x0d not allowed", 0), 0u);
  EXPECT_EQ(error_of("x = [}", false).rfind("x.toml: not valid TOML (toml++", 0), 0u) << error_of("x = [}", false);
}

TEST(Toml, ParseErrorsCarryTomlPlusPlusPositions) {
  EXPECT_EQ(error_of("a = = 2\n").rfind("x.toml:1:5: not valid TOML: ", 0), 0u) << error_of("a = = 2\n");
  EXPECT_EQ(error_of("a = 1\na = 2\n").rfind("x.toml:2:", 0), 0u) << error_of("a = 1\na = 2\n");
}

}  // namespace
}  // namespace commap
