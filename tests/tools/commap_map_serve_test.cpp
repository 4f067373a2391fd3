// commap-map serve (the persistent query mode the ROS map server uses), predict
// --full-precision, render --values and readings: the served answers are predict's and
// render's own, bad requests and bad reloads are refused with a message and the process goes
// on, and readings gives back the stored readings exactly.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "common/le_bytes.hpp"
#include "tests/tools/run_tool.hpp"
#include "tools/lib/link_score.hpp"

namespace {

using commap::test::run_tool;
using commap::test::ScratchDir;
using commap::test::slurp;
using commap::test::spit;
using commap::test::tool_path;

// One `commap-map serve` child with its stdin and stdout as pipes.
class Served {
 public:
  explicit Served(const std::vector<std::string>& args) {
    int in[2], out[2];
    // Close-on-exec, so that no other child (and not this one, past dup2) holds the pipes open
    // and hides the end of the stream.
    if (::pipe2(in, O_CLOEXEC) != 0 || ::pipe2(out, O_CLOEXEC) != 0) return;
    pid_ = ::fork();
    if (pid_ == 0) {
      ::dup2(in[0], 0);
      ::dup2(out[1], 1);
      const int devnull = ::open("/dev/null", O_WRONLY);
      ::dup2(devnull, 2);
      std::vector<char*> argv;
      const std::string bin = tool_path("commap-map").string();
      argv.push_back(const_cast<char*>(bin.c_str()));
      for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
      argv.push_back(nullptr);
      ::execv(bin.c_str(), argv.data());
      ::_exit(127);
    }
    ::close(in[0]);
    ::close(out[1]);
    to_ = in[1];
    from_ = out[0];
  }
  ~Served() {
    close_input();
    if (from_ >= 0) ::close(from_);
    if (pid_ > 0) exit_status();
  }
  void close_input() {
    if (to_ >= 0) ::close(to_);
    to_ = -1;
  }
  int exit_status() {
    int st = 0;
    if (pid_ > 0 && ::waitpid(pid_, &st, 0) == pid_) {
      pid_ = -1;
      status_ = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
    }
    return status_;
  }
  void send_raw(const std::vector<std::uint8_t>& bytes) {
    std::size_t done = 0;
    while (done < bytes.size()) {
      const ssize_t w = ::write(to_, bytes.data() + done, bytes.size() - done);
      if (w <= 0) return;
      done += static_cast<std::size_t>(w);
    }
  }
  // Sends one request, returns the reply's op ('\0' when the stream ended) and body.
  char call(char op, const std::vector<std::uint8_t>& payload, std::vector<std::uint8_t>& body) {
    std::vector<std::uint8_t> req(5 + payload.size());
    req[0] = static_cast<std::uint8_t>(op);
    commap::le::put_u32(req.data() + 1, static_cast<std::uint32_t>(payload.size()));
    if (!payload.empty()) std::memcpy(req.data() + 5, payload.data(), payload.size());  // data() may be null
    send_raw(req);
    std::uint8_t head[5];
    if (!read_n(head, 5)) return '\0';
    body.resize(commap::le::get_u32(head + 1));
    if (!read_n(body.data(), body.size())) return '\0';
    return static_cast<char>(head[0]);
  }

 private:
  bool read_n(std::uint8_t* p, std::size_t n) {
    while (n > 0) {
      const ssize_t r = ::read(from_, p, n);
      if (r <= 0) return false;
      p += r;
      n -= static_cast<std::size_t>(r);
    }
    return true;
  }
  pid_t pid_ = -1;
  int to_ = -1, from_ = -1, status_ = -1;
};

void put_f64(std::vector<std::uint8_t>& b, double v) {
  b.resize(b.size() + 8);
  commap::le::put_f64(b.data() + b.size() - 8, v);
}

std::vector<std::uint8_t> predict_request(const std::vector<std::array<double, 4>>& pairs, double threshold) {
  std::vector<std::uint8_t> b{0};
  put_f64(b, threshold);
  b.resize(b.size() + 4);
  commap::le::put_u32(b.data() + 9, static_cast<std::uint32_t>(pairs.size()));
  for (const auto& p : pairs)
    for (double v : p) put_f64(b, v);
  return b;
}

std::string text(const std::vector<std::uint8_t>& b) { return std::string(b.begin(), b.end()); }

// predict --full-precision's rows for `pairs`.
std::vector<std::array<double, 2>> predict_cli(const ScratchDir& dir, const std::string& cmap,
                                               const std::vector<std::array<double, 4>>& pairs) {
  std::ostringstream s;
  s.precision(17);
  s << "x_src,y_src,x_dst,y_dst\n";
  for (const auto& p : pairs) s << p[0] << "," << p[1] << "," << p[2] << "," << p[3] << "\n";
  spit(dir("pairs.csv"), s.str());
  const auto r = run_tool("commap-map", "predict " + cmap + " --env office --full-precision --pairs " + dir("pairs.csv"));
  EXPECT_EQ(r.status, 0) << r.out;
  std::istringstream lines(r.out);
  std::string line;
  std::getline(lines, line);
  EXPECT_EQ(line, "mean_dbm,std_db");
  std::vector<std::array<double, 2>> rows;
  while (std::getline(lines, line)) {
    std::array<double, 2> v{};
    if (std::sscanf(line.c_str(), "%lf,%lf", &v[0], &v[1]) == 2) rows.push_back(v);
  }
  return rows;
}

// A grid reply's cell i, value k (0 mean, 1 std, 2 p_link).
float grid_cell(const std::vector<std::uint8_t>& body, std::size_t i, int k) {
  float f;
  const std::uint32_t bits = commap::le::get_u32(body.data() + 32 + 12 * i + 4 * static_cast<std::size_t>(k));
  std::memcpy(&f, &bits, 4);
  return f;
}

std::vector<std::uint8_t> grid_request(double x, double y) {
  std::vector<std::uint8_t> req;
  put_f64(req, x);
  put_f64(req, y);
  req.push_back(0);
  put_f64(req, -93.0);
  return req;
}

// P(link) both ways on a sample of the free cells of a grid from (40, 10.5), against predict's
// two directions (where the forward probability is below 1e-3 an asymmetric map's grid keeps
// that bound: its percentage is 0 either way).
void expect_grid_link_probabilities(const ScratchDir& dir_, const std::string& cmap_, const std::vector<std::uint8_t>& body) {
  const std::uint32_t w = commap::le::get_u32(body.data()), h = commap::le::get_u32(body.data() + 4);
  std::vector<std::array<double, 4>> fwd_pairs, rev_pairs;
  std::vector<std::size_t> at;
  for (std::size_t i = 0; i < std::size_t{w} * h; i += 97)
    if (!std::isnan(grid_cell(body, i, 0))) {
      const double x = 0.05 + 0.1 * static_cast<double>(i % w), y = 0.05 + 0.1 * static_cast<double>(i / w);
      fwd_pairs.push_back({40.0, 10.5, x, y});
      rev_pairs.push_back({x, y, 40.0, 10.5});
      at.push_back(i);
    }
  const auto fwd = predict_cli(dir_, cmap_, fwd_pairs), rev = predict_cli(dir_, cmap_, rev_pairs);
  ASSERT_EQ(fwd.size(), at.size());
  ASSERT_EQ(rev.size(), at.size());
  ASSERT_GT(at.size(), 1000u);
  for (std::size_t k = 0; k < at.size(); ++k) {
    const double v1 = fwd[k][1] * fwd[k][1], p1 = commap::tools::probability_above(fwd[k][0], v1, -93.0);
    const double both = commap::tools::link_probability_both_ways(fwd[k][0], v1, rev[k][0], rev[k][1] * rev[k][1], -93.0);
    if (p1 < 1e-3) {
      EXPECT_LE(grid_cell(body, at[k], 2), p1 + 1e-6) << "cell " << at[k];
      EXPECT_GE(grid_cell(body, at[k], 2), both - 1e-6) << "cell " << at[k];
    } else {
      EXPECT_NEAR(grid_cell(body, at[k], 2), both, 1e-6) << "cell " << at[k];
    }
  }
}

class CommapMapServe : public ::testing::Test {
 protected:
  void SetUp() override {
    if (access(tool_path("commap-map").c_str(), X_OK) != 0 || access(tool_path("commap-world").c_str(), X_OK) != 0)
      GTEST_SKIP() << "commap-map or commap-world not built next to this test";
    auto r = run_tool("commap-world", "sample --env office --pairs 500 --seed 3 -o " + dir_("r.csv"));
    ASSERT_EQ(r.status, 0) << r.out;
    r = run_tool("commap-map", "fit --data " + dir_("r.csv") + " --env office --inducing 32 --budget-ms 800 -o " + cmap_);
    ASSERT_EQ(r.status, 0) << r.out;
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> ux(0.5, 79.5), uy(0.5, 29.5);
    for (int i = 0; i < 300; ++i) pairs_.push_back({ux(rng), uy(rng), ux(rng), uy(rng)});
  }
  ScratchDir dir_{"serve"};
  std::string cmap_ = dir_("m.cmap");
  std::vector<std::array<double, 4>> pairs_;
};

// The default (reciprocal) map is symmetric, so serve computes one direction; the seed's
// isotropic kernel is not, so it computes both: each must answer as predict's two directions.
void expect_predict_answers(const ScratchDir& dir_, const std::string& cmap_,
                            const std::vector<std::array<double, 4>>& pairs_) {
  Served s({"serve", cmap_, "--env", "office"});
  std::vector<std::uint8_t> body;
  ASSERT_EQ(s.call('P', predict_request(pairs_, -93.0), body), 'P') << text(body);
  ASSERT_EQ(body.size(), 4 + 24 * pairs_.size());
  ASSERT_EQ(commap::le::get_u32(body.data()), pairs_.size());
  std::vector<std::array<double, 4>> reversed;
  for (const auto& p : pairs_) reversed.push_back({p[2], p[3], p[0], p[1]});
  const auto fwd = predict_cli(dir_, cmap_, pairs_), rev = predict_cli(dir_, cmap_, reversed);
  ASSERT_EQ(fwd.size(), pairs_.size());
  double lo = 0, hi = -200;
  for (std::size_t i = 0; i < pairs_.size(); ++i) {
    const double m = commap::le::get_f64(body.data() + 4 + 24 * i), sd = commap::le::get_f64(body.data() + 12 + 24 * i);
    const double p = commap::le::get_f64(body.data() + 20 + 24 * i);
    EXPECT_EQ(m, fwd[i][0]) << "pair " << i;  // %.17g round-trips: the same double
    EXPECT_EQ(sd, fwd[i][1]) << "pair " << i;
    const double want = commap::tools::link_probability_both_ways(fwd[i][0], fwd[i][1] * fwd[i][1], rev[i][0],
                                                                  rev[i][1] * rev[i][1], -93.0);
    EXPECT_NEAR(p, want, 1e-12) << "pair " << i;
    lo = std::min(lo, p);
    hi = std::max(hi, p);
  }
  EXPECT_LT(lo, 0.01);  // the pairs reach both ends of P(link): the check means something
  EXPECT_GT(hi, 0.99);
  s.close_input();
  EXPECT_EQ(s.exit_status(), 0);
}

TEST_F(CommapMapServe, AnswersExactlyAsPredictWithTheLinkProbabilityBothWays) {
  expect_predict_answers(dir_, cmap_, pairs_);
}

TEST_F(CommapMapServe, AnAsymmetricMapGetsBothDirections) {
  const std::string iso = dir_("iso.cmap");
  const auto r = run_tool("commap-map", "fit --data " + dir_("r.csv") +
                                            " --env office --kernel isotropic --inducing 32 --budget-ms 800 -o " + iso);
  ASSERT_EQ(r.status, 0) << r.out;
  // The isotropic kernel's f(a, b) and f(b, a) differ: the product of two probabilities.
  const auto fwd = predict_cli(dir_, iso, {{20, 15, 40, 10.5}}), rev = predict_cli(dir_, iso, {{40, 10.5, 20, 15}});
  ASSERT_EQ(fwd.size(), 1u);
  ASSERT_GT(std::fabs(fwd[0][0] - rev[0][0]), 1e-6) << "the isotropic map is not symmetric";
  expect_predict_answers(dir_, iso, pairs_);
  Served s({"serve", iso, "--env", "office"});
  std::vector<std::uint8_t> body;
  ASSERT_EQ(s.call('G', grid_request(40.0, 10.5), body), 'G') << text(body);
  expect_grid_link_probabilities(dir_, iso, body);
}

TEST_F(CommapMapServe, GridIsRenderValuesCellByCell) {
  Served s({"serve", cmap_, "--env", "office"});
  std::vector<std::uint8_t> body;
  ASSERT_EQ(s.call('G', grid_request(40.0, 10.5), body), 'G') << text(body);
  const std::uint32_t w = commap::le::get_u32(body.data()), h = commap::le::get_u32(body.data() + 4);
  ASSERT_EQ(w, 800u);
  ASSERT_EQ(h, 300u);
  EXPECT_EQ(commap::le::get_f64(body.data() + 24), 0.1);
  ASSERT_EQ(body.size(), 32 + 12ull * w * h);
  const auto r = run_tool("commap-map", "render " + cmap_ + " --env office --source 40,10.5 -o " + dir_("m.png") +
                                            " --values " + dir_("v.csv"));
  ASSERT_EQ(r.status, 0) << r.out;
  std::istringstream lines(slurp(dir_("v.csv")));
  std::string line;
  std::getline(lines, line);
  EXPECT_EQ(line, "col,row,x,y,walls,mean_dbm,std_db");
  std::vector<bool> drawn(w * h, false);
  std::size_t n = 0;
  auto cell = [&](std::size_t i, int k) { return grid_cell(body, i, k); };
  while (std::getline(lines, line)) {
    unsigned col = 0, row = 0, walls = 0;
    double x = 0, y = 0, mean = 0, sd = 0;
    ASSERT_EQ(std::sscanf(line.c_str(), "%u,%u,%lf,%lf,%u,%lf,%lf", &col, &row, &x, &y, &walls, &mean, &sd), 7) << line;
    const std::size_t i = std::size_t{row} * w + col;
    drawn[i] = true;
    ASSERT_EQ(cell(i, 0), static_cast<float>(mean)) << line;
    ASSERT_EQ(cell(i, 1), static_cast<float>(sd)) << line;
    ++n;
  }
  EXPECT_GT(n, 50000u);
  expect_grid_link_probabilities(dir_, cmap_, body);
  for (std::size_t i = 0; i < std::size_t{w} * h; ++i)
    if (!drawn[i]) {
      ASSERT_TRUE(std::isnan(cell(i, 2))) << "cell " << i << " is not drawn, so not free";
    }
}

TEST_F(CommapMapServe, BadRequestsAreRefusedAndTheProcessGoesOn) {
  Served s({"serve", cmap_, "--env", "office"});
  std::vector<std::uint8_t> body;
  ASSERT_EQ(s.call('P', predict_request({{1, 2, 3, 4}, {1, NAN, 3, 4}}, -93.0), body), 'E');
  EXPECT_NE(text(body).find("pair 1: a coordinate is NaN"), std::string::npos) << text(body);
  ASSERT_EQ(s.call('P', predict_request({{1, 2, 300, 4}}, -93.0), body), 'E');
  EXPECT_NE(text(body).find("pair 0: destination (300, 4) is outside the map"), std::string::npos) << text(body);
  auto short_req = predict_request({{1, 2, 3, 4}}, -93.0);
  short_req.pop_back();
  ASSERT_EQ(s.call('P', short_req, body), 'E');
  EXPECT_NE(text(body).find("does not match its pair count"), std::string::npos);
  ASSERT_EQ(s.call('Z', {}, body), 'E');
  EXPECT_NE(text(body).find("unknown request 0x5a"), std::string::npos);
  // A half-written map is refused and the old one still answers.
  const std::string whole = slurp(cmap_);
  spit(dir_("half.cmap"), whole.substr(0, whole.size() / 2));
  const std::string half = dir_("half.cmap");
  ASSERT_EQ(s.call('L', std::vector<std::uint8_t>(half.begin(), half.end()), body), 'E');
  EXPECT_NE(text(body).find("reload refused, the previous map is still served"), std::string::npos) << text(body);
  const std::string missing = dir_("none.cmap");
  ASSERT_EQ(s.call('L', std::vector<std::uint8_t>(missing.begin(), missing.end()), body), 'E');
  ASSERT_EQ(s.call('P', predict_request({{20, 15, 40, 10.5}}, -93.0), body), 'P');
  ASSERT_EQ(s.call('L', {}, body), 'I') << text(body);  // the same file again
  EXPECT_NE(text(body).find("readings=500"), std::string::npos) << text(body);
  // A length no request has: the stream is broken, and the process says so and ends.
  s.send_raw({'P', 0xff, 0xff, 0xff, 0xff});
  s.close_input();
  EXPECT_EQ(s.exit_status(), 1);
}

TEST_F(CommapMapServe, StartsOnlyWithALoadableMap) {
  spit(dir_("bad.cmap"), "CMAP not a map");
  EXPECT_EQ(run_tool("commap-map", "serve " + dir_("bad.cmap") + " --env office < /dev/null").status, 1);
  EXPECT_EQ(run_tool("commap-map", "serve " + dir_("none.cmap") + " < /dev/null").status, 1);
  EXPECT_EQ(run_tool("commap-map", "serve " + cmap_ + " --env office < /dev/null").status, 0);
  EXPECT_EQ(run_tool("commap-map", "serve").status, 2);
}

TEST_F(CommapMapServe, AMapThatDoesNotLoadIsNamedAtStart) {
  // serve's load() hands its message back instead of printing it; at start it is printed once.
  spit(dir_("bad.cmap"), "CMAP not a map");
  auto r = run_tool("commap-map", "serve " + dir_("bad.cmap") + " --env office < /dev/null");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find("commap-map: " + dir_("bad.cmap") + ": not a .cmap file"), std::string::npos) << r.out;
  r = run_tool("commap-map", "serve " + dir_("none.cmap") + " < /dev/null");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find("commap-map: " + dir_("none.cmap") + ": cannot open"), std::string::npos) << r.out;
  // An environment that does not load: its own message, then serve's.
  r = run_tool("commap-map", "serve " + cmap_ + " --env nosuch < /dev/null");
  EXPECT_NE(r.out.find("commap-map: --env nosuch: cannot be loaded (the message above says why)"), std::string::npos)
      << r.out;
}

TEST_F(CommapMapServe, AnUnknownEnvironmentNameAtStartIsBadUsage) {
  // Issue 21: an --env that is no environment name and no .yaml is the command line's mistake,
  // exit 2 as in fit, predict, render and score; serve exited 1. Its messages are unchanged. A
  // map YAML that does not load is a file that is wrong: still 1.
  auto r = run_tool("commap-map", "serve " + cmap_ + " --env nosuch < /dev/null");
  EXPECT_EQ(r.status, 2) << r.out;
  EXPECT_EQ(r.out,
            "commap-map: --env nosuch: unknown environment 'nosuch': expected one of office, cluttered, willow, grass, "
            "or a map file ending in .yaml\n"
            "commap-map: --env nosuch: cannot be loaded (the message above says why)\n");
  EXPECT_EQ(run_tool("commap-map", "predict " + cmap_ + " --env nosuch --pairs " + dir_("r.csv")).status, 2);
  r = run_tool("commap-map", "serve " + cmap_ + " --env " + dir_("missing.yaml") + " < /dev/null");
  EXPECT_EQ(r.status, 1) << r.out;
  EXPECT_NE(r.out.find("commap-map: --env " + dir_("missing.yaml") + ": cannot be loaded"), std::string::npos) << r.out;
}

TEST_F(CommapMapServe, ReadingsGivesBackTheStoredReadingsExactly) {
  const auto r = run_tool("commap-map", "readings " + cmap_);
  ASSERT_EQ(r.status, 0) << r.out;
  std::istringstream got(r.out), want(slurp(dir_("r.csv")));
  std::string g, w;
  std::getline(got, g);
  std::getline(want, w);
  EXPECT_EQ(g, "x_src,y_src,x_dst,y_dst,rssi_dbm,robot,seq");
  std::size_t n = 0;
  while (std::getline(want, w)) {
    ASSERT_TRUE(std::getline(got, g)) << "row " << n;
    double a[5], b[5];
    unsigned robot = 9, seq = 9;
    ASSERT_EQ(std::sscanf(w.c_str(), "%lf,%lf,%lf,%lf,%lf", &a[0], &a[1], &a[2], &a[3], &a[4]), 5) << w;
    ASSERT_EQ(std::sscanf(g.c_str(), "%lf,%lf,%lf,%lf,%lf,%u,%u", &b[0], &b[1], &b[2], &b[3], &b[4], &robot, &seq), 7) << g;
    for (int k = 0; k < 5; ++k) EXPECT_EQ(a[k], b[k]) << "row " << n;
    EXPECT_EQ(robot, 0u);  // the default ids: robot 0, the row order
    EXPECT_EQ(seq, n);
    ++n;
  }
  EXPECT_FALSE(std::getline(got, g)) << "no extra rows";
  EXPECT_GT(n, 100u);
  // A refit from what it printed is the same data: same count in the new map.
  spit(dir_("back.csv"), r.out);
  const auto fit = run_tool("commap-map", "fit --data " + dir_("back.csv") + " --env office --inducing 16 --budget-ms 200 -o " +
                                              dir_("back.cmap"));
  ASSERT_EQ(fit.status, 0) << fit.out;
  EXPECT_EQ(run_tool("commap-map", "readings " + dir_("back.cmap")).out, r.out);
  EXPECT_EQ(run_tool("commap-map", "readings " + dir_("none.cmap")).status, 1);
  EXPECT_EQ(run_tool("commap-map", "readings").status, 2);
}

}  // namespace
