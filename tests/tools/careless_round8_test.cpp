// The careless-user review of round 8, through the built programs: an output given as "-"
// (standard output) gets the output's bytes only, two outputs that are both "-" are refused
// like two outputs that are one file, and a failed write is reported once, with its reason.
#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "tests/tools/run_tool.hpp"

namespace {

using commap::test::run_tool;
using commap::test::slurp;
using commap::test::spit;

bool built(const std::string& name) { return std::filesystem::exists(commap::test::tool_path(name)); }

// Standard output into `file`, standard error into the result (run_tool's prefix runs in the
// shell that execs the program, after the 2>&1 that sends both to the pipe).
std::string stdout_to(const std::string& file) { return "exec >" + file + ";"; }

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

// Finding 1: with -o - the programs' report lines ("wrote -: ...", a fit's or a plan's summary)
// went to standard output after (or, commap-plan, before) the output itself: a CSV with a last
// line of prose, a PNG or a .cmap with text after its end, a JSON plan behind four lines of
// text, a job file whose last lines were no commands.
TEST(CarelessRound8, AnOutputOnStandardOutputGetsOnlyItsBytes) {
  commap::test::ScratchDir dir("r8-stdout");
  const std::string png_end("IEND\xae\x42\x60\x82", 8);
  if (built("commap-world")) {
    auto r = run_tool("commap-world", "sample --pairs 20 -o -", stdout_to(dir("s.csv")));
    ASSERT_EQ(r.status, 0) << r.out;
    EXPECT_NE(r.out.find("wrote -: 20 readings"), std::string::npos) << r.out;  // on standard error
    const auto rows = lines_of(slurp(dir("s.csv")));
    ASSERT_EQ(rows.size(), 21u) << slurp(dir("s.csv"));
    for (const std::string& row : rows) EXPECT_EQ(row.find("wrote"), std::string::npos) << row;
    r = run_tool("commap-world", "render --source 10,10 -o -", stdout_to(dir("w.png")));
    ASSERT_EQ(r.status, 0) << r.out;
    EXPECT_NE(r.out.find("wrote - ("), std::string::npos) << r.out;
    EXPECT_TRUE(ends_with(slurp(dir("w.png")), png_end));
    // A file output keeps its report on standard output.
    r = run_tool("commap-world", "sample --pairs 20 -o " + dir("f.csv"), stdout_to(dir("report.txt")));
    ASSERT_EQ(r.status, 0) << r.out;
    EXPECT_EQ(slurp(dir("report.txt")).rfind("wrote " + dir("f.csv") + ": 20 readings", 0), 0u) << slurp(dir("report.txt"));
  }
  if (built("commap-world") && built("commap-map")) {
    ASSERT_EQ(run_tool("commap-world", "sample --pairs 200 -o " + dir("r.csv")).status, 0);
    auto r = run_tool("commap-map", "fit --env office --data " + dir("r.csv") + " -o -", stdout_to(dir("m.cmap")));
    ASSERT_EQ(r.status, 0) << r.out;
    EXPECT_NE(r.out.find("wrote -"), std::string::npos) << r.out;
    EXPECT_EQ(slurp(dir("m.cmap")).find("fitted 200 readings"), std::string::npos);
    r = run_tool("commap-map", "info " + dir("m.cmap"));
    EXPECT_EQ(r.status, 0) << r.out;  // the .cmap read back whole, nothing after it
    r = run_tool("commap-map", "render " + dir("m.cmap") + " --env office --source 10,10 -o -", stdout_to(dir("m.png")));
    ASSERT_EQ(r.status, 0) << r.out;
    EXPECT_TRUE(ends_with(slurp(dir("m.png")), png_end));
  }
  if (built("commap-plan")) {
    const auto r = run_tool("commap-plan", "-o -", stdout_to(dir("p.json")));
    ASSERT_EQ(r.status, 0) << r.out;
    EXPECT_NE(r.out.find("G1: "), std::string::npos) << r.out;
    const std::string plan = slurp(dir("p.json"));
    EXPECT_EQ(plan.rfind("{", 0), 0u) << plan.substr(0, 200);
    EXPECT_EQ(plan.find("G1: "), std::string::npos);
  }
  if (built("commap-experiment") && built("commap-sim")) {
    const auto r = run_tool("commap-experiment", "plan --grid small --dir " + dir("exp") + " -o -", stdout_to(dir("jobs.txt")));
    ASSERT_EQ(r.status, 0) << r.out;
    EXPECT_NE(r.out.find("plan: grid small: "), std::string::npos) << r.out;
    const auto jobs = lines_of(slurp(dir("jobs.txt")));
    ASSERT_FALSE(jobs.empty());
    for (const std::string& job : jobs) EXPECT_NE(job.find("commap-sim --env "), std::string::npos) << job;
  }
}

// Finding 2: two outputs both "-" were both written to standard output, one after or inside
// the other (exit 0); they are refused as two outputs that are one file are, with the same
// exit codes those programs give.
TEST(CarelessRound8, TwoOutputsOnStandardOutputAreRefused) {
  commap::test::ScratchDir dir("r8-two");
  if (built("commap-world")) {
    const auto r = run_tool("commap-world", "sample --pairs 20 -o - --censored -");
    EXPECT_EQ(r.status, 2) << r.out;
    EXPECT_EQ(r.out.rfind("commap-world: --censored - is also -o: give two files", 0), 0u) << r.out;
  }
  if (built("commap-world") && built("commap-map")) {
    ASSERT_EQ(run_tool("commap-world", "sample --pairs 100 -o " + dir("r.csv")).status, 0);
    ASSERT_EQ(run_tool("commap-map", "fit --data " + dir("r.csv") + " -o " + dir("m.cmap")).status, 0);
    const auto r = run_tool("commap-map", "render " + dir("m.cmap") + " --env office --source 10,10 -o - --values -");
    EXPECT_EQ(r.status, 2) << r.out.substr(0, 300);
    EXPECT_EQ(r.out.rfind("commap-map: --values -: is also -o; give two files", 0), 0u) << r.out.substr(0, 300);
  }
  if (built("commap-plan")) {
    const auto r = run_tool("commap-plan", "-o - --roadmap-out -");
    EXPECT_EQ(r.status, 2) << r.out.substr(0, 300);
    EXPECT_EQ(r.out.rfind("commap-plan: -o - and --roadmap-out -: are one file; give two", 0), 0u) << r.out.substr(0, 300);
  }
}

std::size_t count_of(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

// Finding 3: a write that failed on a full disk was reported without its reason when it was a
// whole file's (commap-sim's map.cmap, commap-map fit's .cmap: "write failed; the file was left
// as it was") or standard output ("standard output: write failed"), and standard output's
// failure twice, by the output and again on the way out, the second time as if stdout had
// nothing to do with -o; commap-plan -o - said "-: write failed ...; the file was left as it
// was", and commap-map fit -o - "-: write failed; the file was left as it was".
TEST(CarelessRound8, AFailedWriteIsReportedOnceWithItsReason) {
  commap::test::ScratchDir dir("r8-full");
  const std::string full = commap::test::full_disk(0);
  const std::string efbig = "write failed (File too large)";
  const std::vector<std::tuple<std::string, std::string, std::string>> to_stdout = {
      {"commap-world", "sample --pairs 50 -o -", "commap-world: -o standard output: " + efbig},
      {"commap-world", "info", "commap-world: standard output: " + efbig},
      {"commap-plan", "-o -", "commap-plan: --out: standard output: " + efbig},
      {"commap-map", "fit --data " + dir("r.csv") + " -o -", "commap-map: standard output: " + efbig}};
  if (built("commap-world")) {
    ASSERT_EQ(run_tool("commap-world", "sample --pairs 100 -o " + dir("r.csv")).status, 0);
  }
  for (const auto& [name, args, expect] : to_stdout) {
    if (!built(name)) continue;
    const auto r = run_tool(name, args, full + stdout_to(dir("out")));
    EXPECT_EQ(r.status, 1) << name << " " << args << "\n" << r.out;
    EXPECT_NE(r.out.find(expect + "\n"), std::string::npos) << name << " " << args << "\n" << r.out;
    EXPECT_EQ(count_of(r.out, "write failed"), 1u) << name << " " << args << "\n" << r.out;
    EXPECT_EQ(r.out.find("the file was left as it was"), std::string::npos) << name << " " << args << "\n" << r.out;
  }
  if (built("commap-map")) {
    const auto r = run_tool("commap-map", "fit --data " + dir("r.csv") + " -o " + dir("m.cmap"), full);
    EXPECT_EQ(r.status, 1) << r.out;
    EXPECT_NE(r.out.find("commap-map: " + dir("m.cmap") + ": " + efbig + "; the file was left as it was"), std::string::npos)
        << r.out;
  }
  if (built("commap-sim")) {
    // Room for the small files, not for the map (a disk full part way).
    const auto r = run_tool("commap-sim", "--quiet --robots 2 --minutes 0.5 --out " + dir("sim"), commap::test::full_disk(16));
    EXPECT_EQ(r.status, 1) << r.out;
    EXPECT_NE(r.out.find(": " + efbig + "; the file was left as it was"), std::string::npos) << r.out;
  }
}

// Finding 4: a cell size too small for the map was printed with std::to_string ("a cell size
// of 0.500000 m").
TEST(CarelessRound8, ACellSizeTooSmallIsPrintedAsGiven) {
  if (!built("commap-plan")) GTEST_SKIP() << "not built";
  const auto r = run_tool("commap-plan", "--cell 0.5");
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("nodes at a cell size of 0.5 m; use larger cells"), std::string::npos) << r.out;
}

// The minor findings, left open in round 8 and mended after: kobuki-dump's and commap-map
// serve's failed standard output gave no reason; commap-rssi's unusable --capture did not name
// the option; a fit of one reading said "fitted 1 readings". Round 9's: "1 evaluations", "1 rows
// outside the map", and fit --help without the readings' limits. (commap-plan's two outputs
// that are one file now exit 2: TwoOutputsOnStandardOutputAreRefused.)
TEST(CarelessRound8, MinorFindingsAreMended) {
  commap::test::ScratchDir dir("r8-minor");
  const std::string full = commap::test::full_disk(0);
  if (built("kobuki-dump")) {
    commap::test::spit(dir("empty.bin"), "");
    const auto r = run_tool("kobuki-dump", dir("empty.bin"), full + stdout_to(dir("out")));
    EXPECT_EQ(r.status, 1) << r.out;
    EXPECT_EQ(r.out, "kobuki-dump: standard output: write failed (File too large)\n");
  }
  if (built("commap-world") && built("commap-map")) {
    ASSERT_EQ(run_tool("commap-world", "sample --pairs 1 -o " + dir("one.csv")).status, 0);
    auto r = run_tool("commap-map", "fit --data " + dir("one.csv") + " -o " + dir("one.cmap"));
    ASSERT_EQ(r.status, 0) << r.out;
    EXPECT_NE(r.out.find("fitted 1 reading, 1 inducing pair, "), std::string::npos) << r.out;
    // Round 9: "(1 evaluations", "1 rows outside the map".
    const auto at = r.out.find(" ms (");
    ASSERT_NE(at, std::string::npos) << r.out;
    const unsigned evals = static_cast<unsigned>(std::stoul(r.out.substr(at + 5)));
    EXPECT_NE(r.out.find(std::to_string(evals) + (evals == 1 ? " evaluation, " : " evaluations, ")), std::string::npos) << r.out;
    commap::test::spit(dir("off.csv"), "x_src,y_src,x_dst,y_dst,rssi_dbm\n10,10,20,10,-60\n500,10,20,10,-60\n");
    const auto off = run_tool("commap-map", "fit --data " + dir("off.csv") + " --env office -o " + dir("off.cmap"));
    EXPECT_EQ(off.status, 1) << off.out;
    EXPECT_NE(off.out.find(": 1 row outside the map; nothing was used"), std::string::npos) << off.out;
    // Round 9: fit --help did not give the limits a readings file is checked against.
    const auto help = run_tool("commap-map", "fit --help");
    EXPECT_EQ(help.status, 0) << help.out;
    EXPECT_NE(help.out.find("(|x|, |y| <= 100000), rssi_dbm from -120 to 0"), std::string::npos) << help.out;
    // An info request ('I', no payload) whose reply cannot be written.
    commap::test::spit(dir("info.req"), std::string("I\0\0\0\0", 5));
    r = run_tool("commap-map", "serve " + dir("one.cmap"), full + "exec <" + dir("info.req") + ";" + stdout_to(dir("out")));
    EXPECT_EQ(r.status, 1) << r.out;
    EXPECT_NE(r.out.find("commap-map: serve: standard output: write failed (File too large)\n"), std::string::npos) << r.out;
  }
  if (built("commap-rssi")) {
    const std::string folder = dir("x").substr(0, dir("x").rfind('/'));
    const auto r = run_tool("commap-rssi", "lo --count 1 --capture " + folder);
    EXPECT_EQ(r.status, 1) << r.out;
    EXPECT_EQ(r.out.rfind("commap-rssi: --capture " + folder + ": is a directory", 0), 0u) << r.out;
  }
}

}  // namespace
