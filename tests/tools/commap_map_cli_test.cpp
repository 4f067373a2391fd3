// commap-map end to end: fit, predict, info and render on a small simulated data set, and the
// errors for bad CSV rows and damaged map files. Runs the built tool next to this test binary
// (<build>/commap-map); skipped with a message when it has not been built.
#include <gtest/gtest.h>

#include <unistd.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

namespace {

std::string tool() {
  std::array<char, 4096> buf{};
  const ssize_t n = readlink("/proc/self/exe", buf.data(), buf.size() - 1);
  if (n <= 0) return "";
  std::string exe(buf.data(), static_cast<std::size_t>(n));
  const auto tests_dir = exe.rfind("/tests/");
  return tests_dir == std::string::npos ? "" : exe.substr(0, tests_dir) + "/commap-map";
}

struct ToolRun {
  int status = 0;
  std::string out;
};
ToolRun run(const std::string& cmd) {
  ToolRun r;
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  if (p == nullptr) return {-1, ""};
  std::array<char, 4096> buf{};
  std::size_t got = 0;
  while ((got = std::fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), got);
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

std::string temp(const std::string& name) { return ::testing::TempDir() + "commap_map_cli_" + name; }

void write(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

// Readings in the office environment's 80 m x 30 m extent with a path-loss signal.
std::string readings_csv(int n) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> ux(1.0, 79.0), uy(1.0, 29.0);
  std::normal_distribution<double> g(0.0, 1.0);
  std::ostringstream s;
  s << "x_src,y_src,x_dst,y_dst,rssi_dbm\n";
  for (int i = 0; i < n; ++i) {
    const double a = ux(rng), b = uy(rng), c = ux(rng), d = uy(rng);
    const double dist = std::max(std::hypot(a - c, b - d), 1.0);
    s << a << "," << b << "," << c << "," << d << "," << -38.0 - 23.0 * std::log10(dist) + g(rng) << "\n";
  }
  return s.str();
}

class CommapMapCli : public ::testing::Test {
 protected:
  void SetUp() override {
    bin_ = tool();
    if (bin_.empty() || access(bin_.c_str(), X_OK) != 0) GTEST_SKIP() << "commap-map not built next to this test (" << bin_ << ")";
  }
  std::string bin_;
};

TEST_F(CommapMapCli, FitPredictInfoRoundTrip) {
  const std::string data = temp("r.csv"), cmap = temp("m.cmap");
  write(data, readings_csv(400));
  const ToolRun fit = run(bin_ + " fit --data " + data + " --mean pathloss --inducing 32 --budget-ms 3000 -o " + cmap);
  ASSERT_EQ(fit.status, 0) << fit.out;
  EXPECT_NE(fit.out.find("fitted 400 readings, 32 inducing pairs, pathloss mean"), std::string::npos) << fit.out;
  const ToolRun pred = run(bin_ + " predict " + cmap + " --pairs " + data);
  ASSERT_EQ(pred.status, 0) << pred.out;
  std::istringstream lines(pred.out);
  std::string line;
  std::getline(lines, line);
  EXPECT_EQ(line, "mean_dbm,std_db");
  int rows = 0;
  while (std::getline(lines, line)) {
    double m = 0, s = 0;
    ASSERT_EQ(std::sscanf(line.c_str(), "%lf,%lf", &m, &s), 2) << line;
    EXPECT_LT(m, -20.0);
    EXPECT_GE(s, 0.0);
    ++rows;
  }
  EXPECT_EQ(rows, 400);
  const ToolRun info = run(bin_ + " info " + cmap);
  ASSERT_EQ(info.status, 0) << info.out;
  EXPECT_NE(info.out.find("readings        400 stored in the file"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("mean            pathloss"), std::string::npos) << info.out;
  // Without --env the default (map-aware) mean falls back, and says so.
  const ToolRun dflt = run(bin_ + " fit --data " + data + " --inducing 16 -o " + cmap);
  ASSERT_EQ(dflt.status, 0) << dflt.out;
  EXPECT_NE(dflt.out.find("falls back to the path-loss mean"), std::string::npos) << dflt.out;
  EXPECT_EQ(run(bin_ + " fit --data " + data + " --mean map -o " + cmap).status, 2);
}

TEST_F(CommapMapCli, KernelOptionDefaultsToReciprocalAndRejectsUnknownKernels) {
  const std::string data = temp("k.csv"), cmap = temp("k.cmap");
  write(data, readings_csv(300));
  for (const std::string kernel : {"", "reciprocal", "isotropic", "ard"}) {
    const ToolRun fit = run(bin_ + " fit --data " + data + " --mean pathloss --inducing 24 " +
                            (kernel.empty() ? "" : "--kernel " + kernel + " ") + "-o " + cmap);
    ASSERT_EQ(fit.status, 0) << fit.out;
    const std::string expect = kernel.empty() ? "reciprocal" : kernel;
    EXPECT_NE(fit.out.find("pathloss mean, " + expect + " kernel"), std::string::npos) << fit.out;
    const ToolRun info = run(bin_ + " info " + cmap);
    EXPECT_NE(info.out.find("kernel          " + expect + " RBF"), std::string::npos) << info.out;
  }
  const ToolRun bad = run(bin_ + " fit --data " + data + " --kernel matern -o " + cmap);
  EXPECT_NE(bad.status, 0);
  EXPECT_NE(bad.out.find("--kernel"), std::string::npos) << bad.out;
}

TEST_F(CommapMapCli, BadRowsAreRejectedWithTheirLines) {
  const std::string data = temp("bad.csv"), cmap = temp("bad.cmap");
  write(data, "x_src,y_src,x_dst,y_dst,rssi_dbm\n1,2,3,4,-50\n1,2,3\n1,2,x,4,-50\n1,2,3,4,nan\n");
  const ToolRun r = run(bin_ + " fit --data " + data + " -o " + cmap);
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.out.find("line 3: expected 5 fields, got 3"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("line 4: x_dst (field 3) 'x' is not a number"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("line 5: rssi_dbm (field 5) 'nan' is not finite"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("3 bad rows; nothing was used"), std::string::npos) << r.out;
  write(data, "x_src,y_src,x_dst,y_dst,rssi_dbm,robot,seq\n1,2,3,4,-50,1,7\n1,2,3,5,-51,1,7\n");
  const ToolRun dup = run(bin_ + " fit --data " + data + " -o " + cmap);
  EXPECT_EQ(dup.status, 1);
  EXPECT_NE(dup.out.find("line 3: reading (robot 1, seq 7) repeats line 2"), std::string::npos) << dup.out;
}

TEST_F(CommapMapCli, DamagedMapFilesAreClearErrors) {
  const std::string data = temp("r2.csv"), cmap = temp("m2.cmap"), cut = temp("cut.cmap");
  write(data, readings_csv(100));
  ASSERT_EQ(run(bin_ + " fit --data " + data + " --mean constant --inducing 8 -o " + cmap).status, 0);
  std::ifstream in(cmap, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  write(cut, bytes.substr(0, bytes.size() / 2));
  const ToolRun t = run(bin_ + " info " + cut);
  EXPECT_EQ(t.status, 1);
  EXPECT_NE(t.out.find("truncated"), std::string::npos) << t.out;
  bytes[bytes.size() / 2] = static_cast<char>(bytes[bytes.size() / 2] ^ 0x10);
  write(cut, bytes);
  const ToolRun c = run(bin_ + " predict " + cut + " --pairs " + data);
  EXPECT_EQ(c.status, 1);
  EXPECT_NE(c.out.find("checksum mismatch"), std::string::npos) << c.out;
}

// Censored readings end to end: commap-world sample --censored writes the polls that got no
// reply, commap-map fit --censored takes them into the map (EP sites), and the map's link
// probability scores better against the truth; the careless uses are refused.
// 30000 readings of the seed's signal with the path-loss mean (the careless-user review, round
// 8): the lengthscale search reached 47 m, where K_uu sits at its jitter and the sums' rounding
// made Phi indefinite (smallest eigenvalue -7.7e-5); the bound took the residuals for noise
// (noise sd 0.3 dB, beta -4705) and the fit failed ("1 numeric failures"), or with
// --inducing-steps 0 was refused for its beta. vfe.cpp now refuses a gamma at which Phi's
// rounding would move B. The fit must succeed with hyperparameters of the signal's scale.
TEST_F(CommapMapCli, ThirtyThousandReadingsFitWithSaneHyperparameters) {
  const std::string world = bin_.substr(0, bin_.rfind('/')) + "/commap-world";
  if (access(world.c_str(), X_OK) != 0) GTEST_SKIP() << "commap-world not built next to this test";
  const std::string data = temp("big.csv"), cmap = temp("big.cmap");
  ASSERT_EQ(run(world + " sample --pairs 30000 -o " + data).status, 0);
  for (const std::string steps : {"8", "0"}) {
    const ToolRun fit = run(bin_ + " fit --data " + data + " --inducing-steps " + steps + " -o " + cmap);
    ASSERT_EQ(fit.status, 0) << "--inducing-steps " << steps << ": " << fit.out;
    double len = 0, ssd = 0, nsd = 0, b0 = 0, b1 = 0;
    const auto at = fit.out.find("lengthscale ");
    ASSERT_NE(at, std::string::npos) << fit.out;
    ASSERT_EQ(std::sscanf(fit.out.c_str() + at, "lengthscale %lf/%*f m, signal sd %lf dB, noise sd %lf dB, mean beta %lf %lf",
                          &len, &ssd, &nsd, &b0, &b1), 5) << fit.out;
    // The seed's signal: -38 dBm at 1 m, exponent 2.3, shadowing of a few dB.
    EXPECT_GT(nsd, 1.0) << fit.out;
    EXPECT_LT(nsd, 6.0) << fit.out;
    EXPECT_GT(b0, -60.0) << fit.out;
    EXPECT_LT(b0, -20.0) << fit.out;
    EXPECT_GT(b1, 1.5) << fit.out;
    EXPECT_LT(b1, 4.5) << fit.out;
    EXPECT_LT(len, 60.0) << fit.out;
    const ToolRun info = run(bin_ + " info " + cmap);
    ASSERT_EQ(info.status, 0) << info.out;
    EXPECT_NE(info.out.find("readings        30000 stored in the file"), std::string::npos) << info.out;
    EXPECT_NE(info.out.find(", 0 numeric failures)"), std::string::npos) << info.out;
  }
  std::remove(data.c_str());
  std::remove(cmap.c_str());
}

TEST_F(CommapMapCli, CensoredReadingsFromSampleImproveTheFittedMapsLinkScore) {
  const std::string world = bin_.substr(0, bin_.rfind('/')) + "/commap-world";
  if (access(world.c_str(), X_OK) != 0) GTEST_SKIP() << "commap-world not built next to this test";
  const std::string r = temp("cr.csv"), c = temp("cc.csv"), t = temp("ct.csv"), plain = temp("cp.cmap"),
                    cens = temp("cm.cmap");
  const ToolRun s = run(world + " sample --env office --signal realistic --pairs 400 --seed 3 -o " + r + " --censored " + c);
  ASSERT_EQ(s.status, 0) << s.out;
  EXPECT_NE(s.out.find("censored readings (polls below the -93 dBm cutoff)"), std::string::npos) << s.out;
  ASSERT_EQ(run(world + " sample --env office --signal realistic --pairs 3000 --seed 4 --truth-pairs -o " + t).status, 0);
  ASSERT_EQ(run(bin_ + " fit --data " + r + " --env office -o " + plain).status, 0);
  const ToolRun f = run(bin_ + " fit --data " + r + " --censored " + c + " --env office -o " + cens);
  ASSERT_EQ(f.status, 0) << f.out;
  EXPECT_NE(f.out.find("in the posterior through EP sites"), std::string::npos) << f.out;
  auto brier = [&](const std::string& cmap) {
    const ToolRun sc = run(bin_ + " score " + cmap + " --data " + t);
    const auto at = sc.out.find("brier ");
    return at == std::string::npos ? -1.0 : std::stod(sc.out.substr(at + 6));
  };
  const double bp = brier(plain), bc = brier(cens);
  ASSERT_GT(bp, 0.0);
  ASSERT_GT(bc, 0.0);
  EXPECT_LT(bc, 0.9 * bp) << "Brier with censored readings " << bc << ", without " << bp;
  // The same file as -o and --censored, and -o onto the censored input.
  const ToolRun same = run(world + " sample --env office --pairs 10 -o " + r + " --censored " + r);
  EXPECT_EQ(same.status, 2) << same.out;
  EXPECT_NE(same.out.find("is also -o"), std::string::npos) << same.out;
  const std::string dir = r.substr(0, r.rfind('/')), base = r.substr(r.rfind('/') + 1);
  const ToolRun spelt = run("cd " + dir + " && " + world + " sample --env office --pairs 10 -o " + base + " --censored ./" + base);
  EXPECT_EQ(spelt.status, 2) << spelt.out;  // however spelt
  const ToolRun empty_name = run(bin_ + " fit --data " + r + " --censored '' -o " + cens);
  EXPECT_EQ(empty_name.status, 2) << empty_name.out;
  const ToolRun empty_out = run(world + " sample --env office --pairs 10 -o " + r + " --censored ''");
  EXPECT_EQ(empty_out.status, 2) << empty_out.out;
  const ToolRun onto = run(bin_ + " fit --data " + r + " --censored " + c + " -o " + c);
  EXPECT_EQ(onto.status, 1) << onto.out;
  const ToolRun itself = run(bin_ + " fit --data " + r + " --censored " + r + " -o " + cens);
  EXPECT_EQ(itself.status, 2) << itself.out;
  EXPECT_NE(itself.out.find("is also --data"), std::string::npos) << itself.out;
  const ToolRun dropped = run(bin_ + " fit --data " + r + " --censored " + c + " --no-readings -o " + cens);
  EXPECT_EQ(dropped.status, 2) << dropped.out;
  EXPECT_NE(dropped.out.find("--no-readings would drop the censored readings"), std::string::npos) << dropped.out;
  // A censored reading that repeats a reading's id.
  write(c, "x_src,y_src,x_dst,y_dst,rssi_dbm,robot,seq\n1,2,30,4,-93,0,0\n");
  const ToolRun dup = run(bin_ + " fit --data " + r + " --censored " + c + " -o " + cens);
  EXPECT_EQ(dup.status, 1) << dup.out;
  EXPECT_NE(dup.out.find("repeats an id of a reading"), std::string::npos) << dup.out;
}

}  // namespace
