// commap-plan: seed 001's roadmap-graph plan for a team on a map or a roadmap file: G1, R, G_k's
// counts and the plan (configurations robot by robot), written as JSON; prints |V_k|, |E_k| and
// the total moves.
#include <CLI/CLI.hpp>

#include <filesystem>

#include "common/file_io.hpp"
#include "planning/environments.hpp"
#include "planning/map_loader.hpp"
#include "tools/commap-plan/plan_tool.hpp"
#include "tools/lib/cli.hpp"

int main(int argc, char** argv) {
  using namespace commap;
  plan_tool::Settings s;
  CLI::App app{"commap-plan: the roadmap-graph plan of seed 001 (Hsieh, Kumar, Taylor 2004) for a team: G1 from a map "
               "(squares of --cell metres) or a roadmap file, R = every pair of nodes within --range (or the file's "
               "links), the exploration graph G_k's nodes and edges (--cap), and the plan: 2 robots the minimum-cost "
               "open path over G2 (Held-Karp, or local search with a lower bound), more the seed's greedy.\n"
               "Environments: " + std::string(planning::kEnvironmentNames) + " or a ROS map .yaml."};
  std::string robots = "2", cell = "16", range = "50", cap = "-1", exact = "16", work = "100000000";
  std::vector<std::string> starts;
  app.add_option("--env", s.env, "environment name or map .yaml")->capture_default_str();
  app.add_option("--roadmap", s.roadmap, "a roadmap file instead of a map (planning/README.md, \"Roadmap files\")")
      ->excludes("--env")
      ->check(tools::file_name());
  auto whole = [](long lo, long hi) {
    return CLI::Validator(
        [lo, hi](std::string& v) -> std::string {
          const auto n = tools::parse_u64(v);
          if (n && static_cast<long>(*n) >= lo && static_cast<long>(*n) <= hi) return "";
          return "must be a whole decimal number from " + std::to_string(lo) + " to " + std::to_string(hi) + ", got '" + v + "'";
        },
        "INT");
  };
  app.add_option("--robots", robots, "team size, 2..8")->check(whole(2, 8))->capture_default_str();
  app.add_option("--cell", cell, "square size of the map's decomposition, metres (0.5..50)")
      ->check(tools::finite_decimal())
      ->capture_default_str();
  app.add_option("--range", range, "R_c: links between nodes within this many metres (when the roadmap has none)")
      ->check(tools::finite_decimal())
      ->capture_default_str();
  app.add_option("--cap", cap, "G_k's edge cap in moves; 0: none (complete); default the seed's, 2 for G2 and 6 for G3")
      ->capture_default_str();
  app.add_flag("--greedy", s.greedy, "2 robots: the greedy instead of the open-path TSP");
  app.add_option("--exact-max", exact, "Held-Karp up to this many links (<= 20)")->check(whole(0, 20))->capture_default_str();
  app.add_option("--work", work, "the planner's work budget (inner steps)")->check(whole(1000, 100000000000L))->capture_default_str();
  app.add_option("--start", starts, "x,y: a robot's start (repeat per robot; each takes the nearest free node)");
  app.add_option("-o,--out", s.out, "the plan as JSON");
  app.add_option("--roadmap-out", s.roadmap_out, "G1 and R as a roadmap file");
  app.footer("Exit status: 0; 1 for bad input or an output that cannot be written; 2 for bad usage. See tools/README.md, "
             "\"commap-plan\".");
  if (const auto stop = tools::parse_cli(app, argc, argv)) return *stop;
  s.robots = static_cast<int>(*tools::parse_u64(robots));
  s.cell_m = *tools::parse_decimal(cell);
  s.range_m = *tools::parse_decimal(range);
  s.exact_max = static_cast<std::size_t>(*tools::parse_u64(exact));
  s.work = *tools::parse_u64(work);
  if (cap == "-1") {
    s.cap = -1;
  } else if (const auto c = tools::parse_u64(cap); c && *c <= 1000000) {
    s.cap = static_cast<int>(*c);
  } else {
    std::fprintf(stderr, "commap-plan: --cap: must be a whole number of moves (0: no cap), got '%s'\n", cap.c_str());
    return tools::kExitUsage;
  }
  if (!(s.cell_m >= 0.5 && s.cell_m <= 50)) {
    std::fprintf(stderr, "commap-plan: --cell: %g m is outside 0.5..50\n", s.cell_m);
    return tools::kExitUsage;
  }
  if (!(s.range_m > 0 && s.range_m <= 1000)) {
    std::fprintf(stderr, "commap-plan: --range: %g m is outside (0, 1000]\n", s.range_m);
    return tools::kExitUsage;
  }
  // -o "" wrote nothing and exited 0 (an empty name is not "no output").
  for (const char* flag : {"--out", "--roadmap-out"})
    if (app.count(flag) > 0 && (std::string(flag) == "--out" ? s.out : s.roadmap_out).empty()) {
      std::fprintf(stderr, "commap-plan: %s: an empty file name (give a file, or leave the option out)\n", flag);
      return tools::kExitUsage;
    }
  for (const std::string& t : starts) {
    const auto p = tools::parse_point(t);
    if (!p) {
      std::fprintf(stderr, "commap-plan: --start: expected x,y in metres, got '%s'\n", t.c_str());
      return tools::kExitUsage;
    }
    s.starts.push_back(*p);
  }
  if (!s.starts.empty() && s.starts.size() != static_cast<std::size_t>(s.robots)) {
    std::fprintf(stderr, "commap-plan: --start: %zu given for %d robots (give one per robot or none)\n", s.starts.size(), s.robots);
    return tools::kExitUsage;
  }
  // Refused before anything is read or written: -o or --roadmap-out onto the roadmap read, or
  // both outputs onto one file, would leave the user with one of them and lose the other.
  const auto clobbers = [](const char* flag, const std::string& out, std::initializer_list<std::string> inputs) {
    const auto in = out.empty() ? std::nullopt : tools::overwritten_input(out, inputs);
    if (in) std::fprintf(stderr, "commap-plan: %s %s: is %s too; refusing to overwrite it\n", flag, out.c_str(), in->c_str());
    return in.has_value();
  };
  // The map's files, however --env names it (office is planning/envs/office.yaml), and the image
  // its YAML names: -o office.pgm overwrote the map's raster with the plan's JSON. A map that
  // does not resolve or parse is reported when it is loaded.
  std::string env_yaml, env_image;
  if (s.roadmap.empty()) {
    if (auto y = planning::resolve_environment(s.env); y.ok()) {
      env_yaml = y.value();
      if (auto text = read_file(env_yaml, planning::kMaxMapYamlBytes); text.ok()) {
        const std::string t(text.value().begin(), text.value().end());
        if (auto info = planning::parse_map_yaml(t, env_yaml); info.ok()) env_image = info.value().image_path;
      }
    }
  }
  if (clobbers("--out", s.out, {s.roadmap, env_yaml, env_image}) ||
      clobbers("--roadmap-out", s.roadmap_out, {s.roadmap, env_yaml, env_image, s.out}))
    return tools::kExitBadInput;
  // Two outputs not yet written are one file when their paths are, or one is a link to the
  // other's file (same_output).
  if (one_destination(s.out, s.roadmap_out)) {
    std::fprintf(stderr, "commap-plan: -o %s and --roadmap-out %s: are one file; give two\n", s.out.c_str(), s.roadmap_out.c_str());
    return tools::kExitUsage;  // as commap-world's and commap-map's two outputs that are one file
  }
  return tools::finish_stdout("commap-plan", plan_tool::run(s));
}
