// The seed's MILP (5)-(12) as a MathProg model, and a glpsol runner (see milp_writer.hpp).
//
// Read literally from the seed: for follower f, V(f) = W u {p_f^s} and x^f_ij is defined for all
// i, j in V(f), the diagonal included. That matters: a follower given no waypoint satisfies (6)
// only with its start's self-loop x^f_ss = 1, which costs nothing since (10) sums over arcs into
// waypoints only (arcs back into the start are free: the open path). A waypoint's self-loop is
// excluded by (12) with i = j (1 <= |W| (1 - x^f_ww)). (12) is printed in the seed as
// "u_i - u_i + 1"; the MTZ constraint it stands for is u_i - u_j + 1 <= |W| (1 - x_ij).
#include "tests/planning/milp_writer.hpp"

#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace commap::planning::test {

std::string seed_milp_mathprog(std::span<const double> distance, std::size_t followers, std::size_t waypoints) {
  const std::size_t n = followers + waypoints;
  std::ostringstream m;
  m << "# The seed's MILP (5)-(12): min-max multiple travelling salesman paths.\n"
       "param k integer > 0;\n"
       "param nw integer >= 0;\n"
       "set F := 0..k-1;\n"
       "set W := k..k+nw-1;\n"
       "set V{f in F} := W union {f};\n"
       "param d{i in 0..k+nw-1, j in 0..k+nw-1} >= 0;\n"
       "var x{f in F, i in V[f], j in V[f]} binary;\n"
       "var y{f in F, w in W} binary;\n"
       "var u{f in F, w in W} >= 2, <= card(W) + 1;\n"
       "var b;\n"
       "minimize obj: b;\n"
       "s.t. c5{f in F}: sum{j in V[f]} x[f,f,j] = sum{i in V[f]} x[f,i,f];\n"
       "s.t. c6{f in F}: sum{j in V[f]} x[f,f,j] = 1;\n"
       "s.t. c7{f in F, w in W}: sum{i in V[f]} x[f,i,w] = sum{j in V[f]} x[f,w,j];\n"
       "s.t. c8{f in F, w in W}: sum{j in V[f]} x[f,w,j] = y[f,w];\n"
       "s.t. c9{w in W}: sum{f in F} y[f,w] = 1;\n"
       "s.t. c10{f in F}: b >= sum{i in V[f], j in W} d[i,j] * x[f,i,j];\n"
       "s.t. c12{f in F, i in W, j in W}: u[f,i] - u[f,j] + 1 <= card(W) * (1 - x[f,i,j]);\n"
       "solve;\n"
       "printf \"OBJECTIVE %.17g\\n\", b;\n"
       "data;\n";
  m << "param k := " << followers << ";\n";
  m << "param nw := " << waypoints << ";\n";
  m << "param d :";
  for (std::size_t j = 0; j < n; ++j) m << ' ' << j;
  m << " :=\n";
  char buf[40];
  for (std::size_t i = 0; i < n; ++i) {
    m << i;
    for (std::size_t j = 0; j < n; ++j) {
      std::snprintf(buf, sizeof buf, " %.17g", distance[i * n + j]);
      m << buf;
    }
    m << '\n';
  }
  m << ";\nend;\n";
  return m.str();
}

bool glpsol_available() { return std::system("glpsol --version > /dev/null 2>&1") == 0; }

GlpsolOutcome solve_with_glpsol(const std::string& model, int time_limit_s) {
  GlpsolOutcome out;
  std::string tmpl = (std::filesystem::temp_directory_path() / "commap_milp_XXXXXX").string();
  if (mkdtemp(tmpl.data()) == nullptr) {
    out.log = "mkdtemp failed for " + tmpl;
    return out;
  }
  const std::filesystem::path dir = tmpl;
  const std::filesystem::path mod = dir / "assign.mod", log = dir / "glpsol.log";
  {
    std::ofstream f(mod);
    f << model;
  }
  const std::string cmd = "glpsol --math '" + mod.string() + "' --tmlim " + std::to_string(time_limit_s) + " > '" +
                          log.string() + "' 2>&1";
  const int rc = std::system(cmd.c_str());
  {
    std::ifstream f(log);
    std::ostringstream s;
    s << f.rdbuf();
    out.log = s.str();
  }
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
  if (rc == -1 || !WIFEXITED(rc) || WEXITSTATUS(rc) != 0) return out;
  // An objective counts only when the MIP search proved it (not a time-limited incumbent).
  if (out.log.find("INTEGER OPTIMAL SOLUTION FOUND") == std::string::npos) return out;
  const std::size_t at = out.log.find("OBJECTIVE ");
  if (at == std::string::npos) return out;
  out.objective = std::strtod(out.log.c_str() + at + 10, nullptr);
  return out;
}

}  // namespace commap::planning::test
