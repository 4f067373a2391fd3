// tools/scripts/quality_table.py (run as /usr/bin/python3 on the built commap-world and
// commap-map): bad options and inputs fail with one line naming the option or input, not a
// Python traceback, before any fit; --rows picks rows by their exact names. Skipped with a
// message without /usr/bin/python3.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <string>
#include <vector>

#include "tests/tools/run_tool.hpp"

namespace {

using namespace commap;
namespace fs = std::filesystem;

constexpr const char* kPython = "/usr/bin/python3";

fs::path build_dir() { return test::tool_path("commap-world").parent_path(); }
fs::path script() { return build_dir().parent_path() / "tools/scripts/quality_table.py"; }

test::ToolRun table(const test::ScratchDir& d, const std::string& args) {
  const std::string cmd = std::string(kPython) + " " + script().string() + " --build " + build_dir().string() + " --out " +
                          d("q") + " " + args + " 2>&1";
  test::ToolRun r;
  FILE* p = ::popen(cmd.c_str(), "r");
  char buf[4096];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) r.out.append(buf, n);
  const int st = ::pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

#define REQUIRE_READY()                                                                                              \
  if (!fs::exists(kPython) || !fs::exists(script()) || !fs::exists(build_dir() / "commap-world") ||                \
      !fs::exists(build_dir() / "commap-map"))                                                                       \
  GTEST_SKIP() << kPython << ", tools/scripts/quality_table.py, build/commap-world or build/commap-map is missing"

TEST(QualityTable, BadOptionsAndInputsFailWithOneLineNamingThem) {
  REQUIRE_READY();
  test::ScratchDir d("qt");
  struct Case {
    std::string args, expect;
  };
  const std::vector<Case> cases = {
      {"--sizes 200 --envs office --rows nothing", "--rows: unknown row 'nothing' (known: map-aware, no map, constant)"},
      {"--sizes abc --envs office", "--sizes: 'abc' is not a positive number of readings"},
      {"--sizes 200 --envs office --signal ,,", "--signal: no value in ',,'"},
      {"--sizes 200 --envs office,offfice", "unknown environment 'offfice'"},
      {"--sizes 200 --envs office --signal realistic,bogus_key=3", "--signal bogus_key=3: signal.bogus_key: unknown key"},
  };
  for (const auto& c : cases) {
    const auto r = table(d, c.args);
    EXPECT_NE(r.status, 0) << c.args << ": " << r.out;
    EXPECT_NE(r.out.find(c.expect), std::string::npos) << c.args << ": " << r.out;
    EXPECT_EQ(r.out.find("Traceback"), std::string::npos) << c.args << ": " << r.out;
    EXPECT_EQ(r.out.find("| env |"), std::string::npos) << c.args << " printed a table: " << r.out;
    // A bad environment or signal is found before any fit.
    EXPECT_EQ(r.out.find(" RMSE "), std::string::npos) << c.args << " fitted first: " << r.out;
  }
}

TEST(QualityTable, RowsArePickedByTheirExactNames) {
  REQUIRE_READY();
  test::ScratchDir d("qt");
  // An empty item (a doubled comma) once matched every row.
  const auto r = table(d, "--sizes 200 --envs office --rows constant,,");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("| office | 200 | commap, constant |"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("commap, map-aware"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("commap, no map"), std::string::npos) << r.out;
}

}  // namespace
