// The udev rule for the Kobuki (hal/deploy/99-kobuki.rules): one rule, well-formed key/operator/
// value tokens, matching the FTDI FT232R of a Kobuki and assigning name, mode and latency timer.
#include <gtest/gtest.h>

#include <unistd.h>

#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace {

std::string read_rule_file() {
  std::vector<std::string> candidates = {"hal/deploy/99-kobuki.rules"};
  char exe[4096];
  const ssize_t n = ::readlink("/proc/self/exe", exe, sizeof exe - 1);
  if (n > 0) {  // $(BUILD)/tests/test_hal, with $(BUILD) at the top of the tree
    std::string p(exe, static_cast<std::size_t>(n));
    for (int i = 0; i < 3; ++i) p = p.substr(0, p.rfind('/'));
    candidates.push_back(p + "/hal/deploy/99-kobuki.rules");
  }
  for (const std::string& c : candidates) {
    std::ifstream f(c);
    if (f) { std::stringstream s; s << f.rdbuf(); return s.str(); }
  }
  return {};
}

TEST(KobukiUdevRule, MatchesTheKobukiAndSetsNameModeAndLatency) {
  const std::string text = read_rule_file();
  ASSERT_FALSE(text.empty()) << "hal/deploy/99-kobuki.rules not found";
  std::vector<std::string> rules;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (!line.empty() && line[0] != '#') rules.push_back(line);
  }
  ASSERT_EQ(rules.size(), 1u);
  // Every token is KEY or KEY{attr}, an operator, and a double-quoted value, comma separated.
  // (A hand parser: std::regex trips GCC 12's maybe-uninitialized warning under -O1 ASan.)
  std::map<std::string, std::pair<std::string, std::string>> keys;  // key -> (op, value)
  std::string rest = rules[0];
  auto is_key = [](char c) { return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || c == '_' || c == '/' || c == '{' || c == '}'; };
  while (!rest.empty()) {
    std::size_t i = rest.find_first_not_of(' ');
    if (i == std::string::npos) { rest.clear(); break; }
    std::size_t k = i;
    while (k < rest.size() && is_key(rest[k])) ++k;
    const std::string key = rest.substr(i, k - i);
    std::size_t q = rest.find('"', k);
    if (key.empty() || q == std::string::npos) break;
    const std::string op = rest.substr(k, q - k);
    if (op != "==" && op != "!=" && op != "=" && op != "+=" && op != ":=") break;
    const std::size_t q2 = rest.find('"', q + 1);
    if (q2 == std::string::npos) break;
    keys[key] = {op, rest.substr(q + 1, q2 - q - 1)};
    rest = rest.substr(q2 + 1);
    const std::size_t comma = rest.find_first_not_of(' ');
    if (comma == std::string::npos) { rest.clear(); break; }
    if (rest[comma] != ',') break;
    rest = rest.substr(comma + 1);
  }
  EXPECT_TRUE(rest.empty()) << "unparsed: " << rest;
  using P = std::pair<std::string, std::string>;
  EXPECT_EQ(keys["SUBSYSTEM"], (P{"==", "tty"}));
  EXPECT_EQ(keys["ATTRS{idVendor}"], (P{"==", "0403"}));
  EXPECT_EQ(keys["ATTRS{idProduct}"], (P{"==", "6001"}));
  EXPECT_EQ(keys["ATTRS{serial}"], (P{"==", "kobuki*"}));
  EXPECT_EQ(keys["SYMLINK"], (P{"+=", "kobuki"}));
  EXPECT_EQ(keys["MODE"].second, "0666");
  EXPECT_EQ(keys["ATTR{device/latency_timer}"], (P{"=", "1"}));
}

}  // namespace
