// The udev rule for the Kobuki (hal/deploy/99-kobuki.rules): one rule, well-formed key/operator/
// value tokens, matching the FTDI FT232R of a Kobuki and assigning name, mode and latency timer.
#include <gtest/gtest.h>

#include <unistd.h>

#include <fstream>
#include <map>
#include <regex>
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
  const std::regex token(R"re(\s*([A-Z]+(\{[A-Za-z_/]+\})?)(==|!=|\+=|:=|=)"([^"]*)"\s*(,|$))re");
  std::map<std::string, std::pair<std::string, std::string>> keys;  // key -> (op, value)
  std::string rest = rules[0];
  std::smatch m;
  while (!rest.empty() && std::regex_search(rest, m, token, std::regex_constants::match_continuous)) {
    keys[m[1]] = {m[3], m[4]};
    rest = m.suffix();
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
