// The layer order of DESIGN.md, read off every #include of the project's sources: common/
// includes nothing of the project; planning/ and estimation/ only common/ and themselves;
// hal/ only common/ and itself, except its simulated board (hal/fake/), which may also include
// planning/ for the world it simulates, and which no real driver includes; firmware/ anything
// but tools/; tools/ anything; nothing includes tests/ but tests.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

// The folder a project path belongs to for the rules: "hal/fake" is its own, the rest by the
// first component.
std::string layer_of(const std::string& path) {
  if (path.rfind("hal/fake/", 0) == 0) return "hal/fake";
  return path.substr(0, path.find('/'));
}

// Empty when `file` may include `target` (both project paths), else why not.
std::string violation(const std::string& file, const std::string& target) {
  const std::string from = layer_of(file), to = layer_of(target);
  auto allowed = [&](std::initializer_list<const char*> layers) {
    for (const char* l : layers) if (to == l) return true;
    return false;
  };
  bool ok = false;
  if (from == "common") ok = allowed({"common"});
  else if (from == "planning") ok = allowed({"common", "planning"});
  else if (from == "estimation") ok = allowed({"common", "estimation"});
  else if (from == "hal") ok = allowed({"common", "hal"});
  else if (from == "hal/fake") ok = allowed({"common", "hal", "hal/fake", "planning"});
  else if (from == "firmware") ok = allowed({"common", "planning", "estimation", "hal", "hal/fake", "firmware"});
  else if (from == "tools") ok = to != "tests";
  else if (from == "tests") ok = true;
  else return "unknown layer '" + from + "'";
  return ok ? std::string() : from + "/ may not include " + to + "/";
}

// The path of a `#include "path"` line, or empty for any other line (std::regex is avoided: gcc
// warns inside it under the sanitizers).
std::string quoted_include(const std::string& line) {
  std::size_t i = line.find_first_not_of(" \t");
  if (i == std::string::npos || line[i] != '#') return {};
  i = line.find_first_not_of(" \t", i + 1);
  if (i == std::string::npos || line.compare(i, 7, "include") != 0) return {};
  i = line.find_first_not_of(" \t", i + 7);
  if (i == std::string::npos || line[i] != '"') return {};
  const std::size_t end = line.find('"', i + 1);
  return end == std::string::npos ? std::string() : line.substr(i + 1, end - i - 1);
}

// The project root: where the Makefile and common/ are, from the working directory up.
fs::path project_root() {
  for (fs::path p = fs::current_path(); !p.empty(); p = p.parent_path()) {
    if (fs::exists(p / "Makefile") && fs::is_directory(p / "common") && fs::is_directory(p / "estimation")) return p;
    if (p == p.parent_path()) break;
  }
  return {};
}

TEST(IncludeOrder, RulesSayWhatDesignSays) {
  EXPECT_EQ(violation("common/a.hpp", "common/b.hpp"), "");
  EXPECT_NE(violation("common/a.hpp", "planning/b.hpp"), "");
  EXPECT_NE(violation("estimation/a.cpp", "planning/b.hpp"), "");
  EXPECT_NE(violation("planning/a.cpp", "estimation/b.hpp"), "");
  EXPECT_NE(violation("hal/motor_base.hpp", "estimation/pose/odometry.hpp"), "");
  EXPECT_NE(violation("hal/kobuki/kobuki_base.hpp", "planning/occupancy_grid.hpp"), "");
  EXPECT_NE(violation("hal/kobuki/kobuki_base.hpp", "hal/fake/signal_model.hpp"), "");
  EXPECT_EQ(violation("hal/fake/signal_model.hpp", "planning/occupancy_grid.hpp"), "");
  EXPECT_NE(violation("hal/fake/signal_model.hpp", "estimation/types.hpp"), "");
  EXPECT_EQ(violation("firmware/loop.cpp", "estimation/comm_map.hpp"), "");
  EXPECT_NE(violation("firmware/loop.cpp", "tools/lib/render.hpp"), "");
  EXPECT_EQ(violation("tools/commap-map/fit.cpp", "firmware/x.hpp"), "");
  EXPECT_NE(violation("tools/commap-map/fit.cpp", "tests/support/heap_tripwire.hpp"), "");
  EXPECT_EQ(quoted_include("#include \"common/pose.hpp\""), "common/pose.hpp");
  EXPECT_EQ(quoted_include("  #  include \"a/b.hpp\"  // why"), "a/b.hpp");
  EXPECT_EQ(quoted_include("#include <vector>"), "");
  EXPECT_EQ(quoted_include("// #include \"x.hpp\""), "");
}

TEST(IncludeOrder, EveryProjectIncludeGoesDownward) {
  const fs::path root = project_root();
  ASSERT_FALSE(root.empty()) << "run from inside the project (make test does)";
  std::vector<std::string> problems;
  int files = 0, includes = 0;
  for (const char* top : {"common", "planning", "estimation", "hal", "firmware", "tools", "tests"}) {
    if (!fs::is_directory(root / top)) continue;
    for (const auto& e : fs::recursive_directory_iterator(root / top)) {
      if (!e.is_regular_file()) continue;
      const std::string ext = e.path().extension().string();
      if (ext != ".hpp" && ext != ".cpp" && ext != ".h") continue;
      const std::string rel = fs::relative(e.path(), root).generic_string();
      ++files;
      std::ifstream in(e.path());
      std::string line;
      int n = 0;
      while (std::getline(in, line)) {
        ++n;
        const std::string target = quoted_include(line);
        if (target.empty()) continue;
        ++includes;
        // Every quoted include is a project path from the root (the build uses -I. only).
        if (!fs::exists(root / target)) {
          problems.push_back(rel + ":" + std::to_string(n) + ": \"" + target + "\" is not a path from the project root");
          continue;
        }
        if (const std::string why = violation(rel, target); !why.empty())
          problems.push_back(rel + ":" + std::to_string(n) + ": includes " + target + " (" + why + ")");
      }
    }
  }
  EXPECT_GT(files, 100);
  EXPECT_GT(includes, 300);
  std::string all;
  for (const auto& p : problems) all += "\n  " + p;
  EXPECT_TRUE(problems.empty()) << problems.size() << " includes go against the layer order:" << all;
}

}  // namespace
