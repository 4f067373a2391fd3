// commap-plan: counts and plans with known answers from roadmap files (the hand-counted path of
// four nodes of tests/planning/exploration_graph_test.cpp), the JSON and roadmap outputs, the
// office map, and bad input and usage (exit 1 and 2 with the input named).
#include <gtest/gtest.h>

#include <filesystem>
#include <string>
#include <vector>

#include "tests/tools/run_tool.hpp"
#include "tools/lib/json.hpp"

namespace {

using commap::test::run_tool;
using commap::test::slurp;
using commap::test::spit;
using commap::tools::Json;

class CommapPlan : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!std::filesystem::exists(commap::test::tool_path("commap-plan"))) GTEST_SKIP() << "commap-plan is not built";
  }
  commap::test::ScratchDir dir{"plan"};
};

const char* kPath4 =
    "roadmap 1\nnode 0 0 0\nnode 1 1 0\nnode 2 2 0\nnode 3 3 0\n"
    "edge 0 1\nedge 1 2\nedge 2 3\nlink 0 1\nlink 1 2\nlink 2 3\nlink 0 3\n";

TEST_F(CommapPlan, CountsAndPlansAPathOfFour) {
  spit(dir("p.roadmap"), kPath4);
  const auto two = run_tool("commap-plan", "--roadmap " + dir("p.roadmap") + " -o " + dir("p.json"));
  ASSERT_EQ(two.status, 0) << two.out;
  EXPECT_NE(two.out.find("G1: 4 nodes, 3 edges"), std::string::npos) << two.out;
  EXPECT_NE(two.out.find("R: 4 links"), std::string::npos) << two.out;
  EXPECT_NE(two.out.find("G2: 4 nodes, 5 edges (cap 2 moves)"), std::string::npos) << two.out;
  EXPECT_NE(two.out.find("6 total moves"), std::string::npos) << two.out;  // start on nodes 0, 1
  EXPECT_NE(two.out.find("proven optimal"), std::string::npos) << two.out;
  const std::string json = slurp(dir("p.json"));
  EXPECT_NE(json.find("\"total_moves\": 6"), std::string::npos) << json;
  EXPECT_NE(json.find("\"optimal\": true"), std::string::npos);
  // The file parses, with its keys in order and the counts printed above.
  const Json j = Json::parse(json, nullptr, false);
  ASSERT_TRUE(j.is_object()) << json;
  std::vector<std::string> keys;
  for (const auto& [k, v] : j.items()) keys.push_back(k);
  EXPECT_EQ(keys, (std::vector<std::string>{"robots", "source", "g1", "links", "gk", "method", "total_moves", "lower_bound",
                                            "optimal", "complete", "nodes", "steps"}));
  EXPECT_EQ(j.at("robots"), 2);
  EXPECT_EQ(j.at("source"), "roadmap");
  EXPECT_EQ(j.at("g1"), Json::parse(R"({"nodes": 4, "edges": 3})"));
  EXPECT_EQ(j.at("links"), 4);
  EXPECT_EQ(j.at("gk"), Json::parse(R"({"nodes": 4, "edges": 5, "cap": 2})"));
  EXPECT_EQ(j.at("nodes"), Json::parse("[[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [3.0, 0.0]]"));
  // Every step names each robot's node; the moves sum to the total and every link is measured once.
  long moves = 0;
  std::size_t measured = 0;
  for (const Json& st : j.at("steps")) {
    EXPECT_EQ(st.at("at").size(), 2u);
    moves += st.at("moves").get<long>();
    measured += st.at("measured").size();
  }
  EXPECT_EQ(moves, 6);
  EXPECT_EQ(measured, 4u);
  const auto three = run_tool("commap-plan", "--roadmap " + dir("p.roadmap") + " --robots 3 --cap 1");
  ASSERT_EQ(three.status, 0) << three.out;
  EXPECT_NE(three.out.find("G3: 4 nodes, 3 edges (cap 1 moves)"), std::string::npos) << three.out;
  EXPECT_NE(three.out.find("plan: greedy"), std::string::npos) << three.out;
  const auto complete = run_tool("commap-plan", "--roadmap " + dir("p.roadmap") + " --robots 3 --cap 0");
  EXPECT_NE(complete.out.find("G3: 4 nodes, 6 edges (cap 0 moves)"), std::string::npos) << complete.out;
}

TEST_F(CommapPlan, OfficeMapAndItsRoadmapFile) {
  const auto r = run_tool("commap-plan", "--env office --cell 12 --range 10 --roadmap-out " + dir("o.roadmap") + " -o " + dir("o.json"));
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("G2: "), std::string::npos) << r.out;
  // The written roadmap (G1 with its links) plans the same.
  const auto again = run_tool("commap-plan", "--roadmap " + dir("o.roadmap"));
  ASSERT_EQ(again.status, 0) << again.out;
  const auto g1 = [](const std::string& s) { return s.substr(0, s.find("\nplan")); };
  EXPECT_EQ(g1(r.out), g1(again.out));
}

// An output onto the roadmap read, or both outputs onto one file, is refused before anything is
// written: the roadmap file is left as it was.
TEST_F(CommapPlan, RefusesAnOutputThatIsAnInput) {
  spit(dir("p.roadmap"), kPath4);
  for (const std::string& args : {"-o " + dir("p.roadmap"), "--roadmap-out " + dir("./p.roadmap"),
                                  "-o " + dir("x.json") + " --roadmap-out " + dir("x.json")}) {
    const auto r = run_tool("commap-plan", "--roadmap " + dir("p.roadmap") + " " + args);
    // Onto an input: exit 1 (a file is wrong); two outputs that are one file: exit 2 (usage), as
    // commap-world's and commap-map's.
    EXPECT_EQ(r.status, args.find("x.json") == std::string::npos ? 1 : 2) << args << ": " << r.out;
    EXPECT_NE(r.out.find(r.out.find("x.json") == std::string::npos ? "refusing to overwrite" : "are one file"), std::string::npos)
        << args << ": " << r.out;
    EXPECT_EQ(slurp(dir("p.roadmap")), kPath4) << args;
    EXPECT_FALSE(std::filesystem::exists(dir("x.json"))) << args;
  }
}

// Found by the careless-user review (round 5): an edge or link given twice was reported as
// "p.roadmap: edge 0 1 is given twice", the one roadmap error without a line (planning/README.md:
// every error names the file and the line), in a file of hundreds of edges.
TEST_F(CommapPlan, AnEdgeGivenTwiceNamesBothLines) {
  spit(dir("twice.roadmap"), std::string(kPath4) + "# again, the other way round\nedge 2 1\n");
  auto r = run_tool("commap-plan", "--roadmap " + dir("twice.roadmap"));
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find(dir("twice.roadmap") + ":14: edge 1 2 is given twice (first on line 7)"), std::string::npos) << r.out;
  spit(dir("links.roadmap"), std::string(kPath4) + "link 0 3\nlink 0 2\nlink 3 0\n");
  r = run_tool("commap-plan", "--roadmap " + dir("links.roadmap"));
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find(dir("links.roadmap") + ":13: link 0 3 is given twice (first on line 12)"), std::string::npos) << r.out;
}

TEST_F(CommapPlan, BadInputAndUsage) {
  spit(dir("bad.roadmap"), "roadmap 1\nnode 0 0 0\nedge 0 1\n");
  const auto bad = run_tool("commap-plan", "--roadmap " + dir("bad.roadmap"));
  EXPECT_EQ(bad.status, 1);
  EXPECT_NE(bad.out.find("bad.roadmap:3: edge"), std::string::npos) << bad.out;
  const auto missing = run_tool("commap-plan", "--roadmap " + dir("none.roadmap"));
  EXPECT_EQ(missing.status, 1);
  EXPECT_NE(missing.out.find("none.roadmap"), std::string::npos) << missing.out;
  const auto env = run_tool("commap-plan", "--env nowhere.yaml");
  EXPECT_EQ(env.status, 1) << env.out;
  spit(dir("p.roadmap"), kPath4);
  const auto out = run_tool("commap-plan", "--roadmap " + dir("p.roadmap") + " -o " + dir("no/such/dir/p.json"));
  EXPECT_EQ(out.status, 1) << out.out;
  EXPECT_NE(out.out.find("--out"), std::string::npos) << out.out;
  EXPECT_EQ(run_tool("commap-plan", "--robots 9").status, 2);
  EXPECT_EQ(run_tool("commap-plan", "--robots 0x2").status, 2);
  EXPECT_EQ(run_tool("commap-plan", "--cell 0.1").status, 2);
  EXPECT_EQ(run_tool("commap-plan", "--range nan").status, 2);
  EXPECT_EQ(run_tool("commap-plan", "--cap -3").status, 2);
  const auto starts = run_tool("commap-plan", "--robots 3 --start 1,1");
  EXPECT_EQ(starts.status, 2);
  EXPECT_NE(starts.out.find("1 given for 3 robots"), std::string::npos) << starts.out;
  EXPECT_EQ(run_tool("commap-plan", "--roadmap x --env office").status, 2);
  const auto five = run_tool("commap-plan", "--roadmap " + dir("p.roadmap") + " --robots 5");
  EXPECT_EQ(five.status, 1) << five.out;  // 5 robots, 4 nodes
}

// Issue 21, case 5: starts far off the map were snapped to nodes in silence, exit 0.
TEST_F(CommapPlan, StartsOffTheMapAreRefusedAndSnappedStartsAreShown) {
  // A value out of its range: usage, exit 2 (README.md, "Exit codes"; it was 1).
  auto r = run_tool("commap-plan", "--start 1e9,1e9 --start -5e8,3 -o " + dir("p.json"));
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("--start 1e+09,1e+09 (robot 0): is outside the map office (x 0..80, y 0..30 m)"), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists(dir("p.json")));
  spit(dir("p.roadmap"), kPath4);
  r = run_tool("commap-plan", "--roadmap " + dir("p.roadmap") + " --range 5 --start 0,0 --start 9,0");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_NE(r.out.find("--start 9,0 (robot 1): is more than --range 5 m outside the roadmap's nodes"), std::string::npos) << r.out;
  r = run_tool("commap-plan", "--roadmap " + dir("p.roadmap") + " --range 5 --start 0,0 --start 3.2,0.1");
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("start 1: 3.2,0.1 -> node 3 at 3.00,0.00 (0.22 m away)"), std::string::npos) << r.out;
}

// Issue 21, case 6: -o "" and --roadmap-out "" exited 0 and wrote nothing.
TEST_F(CommapPlan, AnEmptyOutputNameIsBadUsage) {
  for (const std::string flag : {"-o", "--out", "--roadmap-out"}) {
    const auto r = run_tool("commap-plan", flag + " ''");
    EXPECT_EQ(r.status, 2) << flag << "\n" << r.out;
    EXPECT_NE(r.out.find("an empty file name"), std::string::npos) << flag << "\n" << r.out;
  }
}

// Found by the careless-user review (round 4): -o onto the map's image (office.pgm) replaced the
// raster with the plan's JSON, and -o onto the YAML of an environment given by name (--env office)
// was not refused either: only the --env string itself was compared with -o.
TEST_F(CommapPlan, RefusesAnOutputOntoTheMapsYamlOrImageHoweverTheMapIsNamed) {
  const std::string pgm = "P2\n3 3\n255\n0 0 0\n0 255 0\n0 0 0\n";
  const std::string yaml = "image: office.pgm\nresolution: 1.0\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";
  spit(dir("office.pgm"), pgm);
  spit(dir("office.yaml"), yaml);
  const std::string env_dir = "export COMMAP_ENV_DIR=" + dir("") + ";";
  for (const std::string& args : {"--env " + dir("office.yaml") + " -o " + dir("office.pgm"),
                                  "--env " + dir("office.yaml") + " --roadmap-out " + dir("./office.pgm"),
                                  "--env office -o " + dir("office.yaml"), "--env office -o " + dir("office.pgm")}) {
    const auto r = run_tool("commap-plan", args, env_dir);
    EXPECT_EQ(r.status, 1) << args << ": " << r.out;
    EXPECT_NE(r.out.find("refusing to overwrite it"), std::string::npos) << args << ": " << r.out;
    EXPECT_EQ(slurp(dir("office.pgm")), pgm) << args;
    EXPECT_EQ(slurp(dir("office.yaml")), yaml) << args;
  }
}

// Found by the careless-user review (round 4): with both outputs on a full disk the roadmap was
// replaced and then the plan's write failed (exit 1): a new roadmap beside the old plan. Now
// both are written and flushed before either replaces its file.
TEST_F(CommapPlan, AFullDiskReplacesNeitherOutput) {
  spit(dir("p.roadmap"), kPath4);
  spit(dir("out.roadmap"), "old roadmap\n");
  spit(dir("p.json"), "old plan\n");
  // 1 block (512 bytes): the path of four's roadmap fits, its plan does not.
  const auto r = run_tool("commap-plan", "--roadmap " + dir("p.roadmap") + " --roadmap-out " + dir("out.roadmap") + " -o " + dir("p.json"),
                          commap::test::full_disk(1));
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("commap-plan: --out: " + dir("p.json") + ": write failed"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("(--roadmap-out was not written either)"), std::string::npos) << r.out;
  EXPECT_EQ(slurp(dir("out.roadmap")), "old roadmap\n");
  EXPECT_EQ(slurp(dir("p.json")), "old plan\n");
  EXPECT_EQ(dir.entries(), 3u) << "a temporary file was left behind";
  const auto ok = run_tool("commap-plan", "--roadmap " + dir("p.roadmap") + " --roadmap-out " + dir("out.roadmap") + " -o " + dir("p.json"));
  EXPECT_EQ(ok.status, 0) << ok.out;
  EXPECT_NE(slurp(dir("out.roadmap")), "old roadmap\n");
}

// Careless-user review, round 10: an output in a folder that does not exist, or a directory,
// was found unwritable only after the whole plan had been made (its work budget spent). Now it
// is said first, nothing is planned, and neither output is written.
TEST_F(CommapPlan, AnOutputThatCannotBeWrittenIsSaidBeforeThePlanning) {
  spit(dir("p.roadmap"), kPath4);
  std::filesystem::create_directories(dir("adir"));
  for (const std::string& args : {"-o " + dir("nodir/p.json"), "-o " + dir("adir"),
                                  "--roadmap-out " + dir("out.roadmap") + " -o " + dir("nodir/p.json")}) {
    const auto r = run_tool("commap-plan", "--roadmap " + dir("p.roadmap") + " " + args);
    EXPECT_EQ(r.status, 1) << args << ": " << r.out;
    EXPECT_NE(r.out.find("nothing was planned"), std::string::npos) << args << ": " << r.out;
    EXPECT_EQ(r.out.find("G1: "), std::string::npos) << args << ": planned anyway: " << r.out;  // the plan's report
    EXPECT_FALSE(std::filesystem::exists(dir("out.roadmap"))) << args;
    EXPECT_FALSE(std::filesystem::exists(dir("nodir"))) << args;
  }
  EXPECT_EQ(dir.entries(), 2u) << "a temporary file was left behind";
}

// Issue 21, case 7: a map with one free cell said "the free space has no component 0".
TEST_F(CommapPlan, AMapWithOneFreeCellSaysHowManyNodesItMakes) {
  spit(dir("one.pgm"), std::string("P2\n3 3\n255\n0 0 0\n0 255 0\n0 0 0\n"));
  spit(dir("one.yaml"), "image: one.pgm\nresolution: 1.0\norigin: [0, 0, 0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n");
  const auto r = run_tool("commap-plan", "--env " + dir("one.yaml"));
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("2 robots need as many nodes; G1 has 1"), std::string::npos) << r.out;
}

}  // namespace
