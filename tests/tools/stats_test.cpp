// tools/lib/stats: the incomplete beta, F and t distributions and one-way ANOVA against
// scipy (Debian's python3-scipy, run as /usr/bin/python3) on the same numbers; skipped with a
// message when scipy is not installed. Plus the cases scipy is not needed for.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "common/rng.hpp"
#include "tests/tools/run_tool.hpp"
#include "tools/lib/stats.hpp"

namespace {

using namespace commap;
using namespace commap::tools;

constexpr const char* kPython = "/usr/bin/python3";

bool have_scipy() {
  const std::string cmd = std::string(kPython) + " -c 'import scipy.stats' >/dev/null 2>&1";
  return std::system(cmd.c_str()) == 0;
}

// Runs a Python script and gives back its standard output.
std::string python(const test::ScratchDir& dir, const std::string& script) {
  test::spit(dir("check.py"), script);
  const std::string cmd = std::string(kPython) + " " + dir("check.py") + " 2>&1";
  std::string out;
  FILE* p = ::popen(cmd.c_str(), "r");
  if (p == nullptr) return out;
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  ::pclose(p);
  return out;
}

std::vector<double> numbers(const std::string& text) {
  std::vector<double> v;
  std::istringstream in(text);
  std::string tok;
  while (in >> tok) v.push_back(tok == "inf" ? std::numeric_limits<double>::infinity() : std::stod(tok));
  return v;
}

std::string py_list(const std::vector<double>& v) {
  std::string s = "[";
  char buf[64];
  for (double x : v) {
    std::snprintf(buf, sizeof buf, "%.17g,", x);
    s += buf;
  }
  return s + "]";
}

// Groups like a grid's final RMSEs: k strategies x n runs, the means apart by `shift` sds.
std::vector<std::vector<double>> groups_of(std::uint64_t seed, int k, std::vector<int> sizes, double shift) {
  SplitMix64 rng(seed);
  std::vector<std::vector<double>> g(static_cast<std::size_t>(k));
  for (int i = 0; i < k; ++i)
    for (int j = 0; j < sizes[static_cast<std::size_t>(i)]; ++j) {
      // Box-Muller from two uniforms.
      const double u1 = rng.uniform_open(), u2 = rng.uniform_open();
      const double z = std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
      g[static_cast<std::size_t>(i)].push_back(2.0 + shift * i + 0.3 * z);
    }
  return g;
}

void expect_close(double ours, double theirs, double rel, const std::string& what) {
  if (std::isinf(theirs)) {
    EXPECT_TRUE(std::isinf(ours)) << what;
    return;
  }
  EXPECT_NEAR(ours, theirs, rel * std::max(std::fabs(theirs), 1e-300)) << what << ": ours " << ours << ", scipy " << theirs;
}

TEST(Stats, OneWayAnovaEqualsScipyFOneway) {
  if (!have_scipy()) GTEST_SKIP() << kPython << " with scipy is not installed (Debian python3-scipy): the ANOVA is not checked";
  // Two strategies x 5 runs (the seed's PM against RAND), three strategies (PM, RM, RAND),
  // unequal sizes, groups far apart (p near 1e-12) and identical in distribution.
  std::vector<std::vector<std::vector<double>>> cases = {
      groups_of(1, 2, {5, 5}, 0.5),  groups_of(2, 3, {5, 5, 5}, 0.2), groups_of(3, 3, {2, 7, 4}, 0.1),
      groups_of(4, 2, {5, 5}, 3.0),  groups_of(5, 4, {30, 30, 30, 30}, 0.0), groups_of(6, 2, {2, 2}, 1.0),
      {{0.0797, 0.0801, 0.0812, 0.0790, 0.0805}, {0.0830, 0.0842, 0.0828, 0.0851, 0.0837}},
  };
  test::ScratchDir dir("stats");
  std::string script = "from scipy.stats import f_oneway\ncases = [\n";
  for (const auto& c : cases) {
    script += "  [";
    for (const auto& g : c) script += py_list(g) + ",";
    script += "],\n";
  }
  script += "]\nfor c in cases:\n  r = f_oneway(*c)\n  print(repr(float(r.statistic)), repr(float(r.pvalue)))\n";
  const std::vector<double> ref = numbers(python(dir, script));
  ASSERT_EQ(ref.size(), 2 * cases.size()) << python(dir, script);
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const Anova a = one_way_anova(cases[i]);
    ASSERT_TRUE(a.valid) << "case " << i;
    expect_close(a.f, ref[2 * i], 1e-10, "F of case " + std::to_string(i));
    expect_close(a.p, ref[2 * i + 1], 1e-8, "p of case " + std::to_string(i));
  }
}

TEST(Stats, IncompleteBetaFAndTEqualScipy) {
  if (!have_scipy()) GTEST_SKIP() << kPython << " with scipy is not installed (Debian python3-scipy): the distributions are not checked";
  struct Abx {
    double a, b, x;
  };
  const std::vector<Abx> beta = {{0.5, 0.5, 0.3}, {1, 1, 0.7},     {2.5, 4, 0.01},  {4, 0.5, 0.999}, {30, 40, 0.45},
                                 {500, 200, 0.7}, {0.1, 10, 1e-6}, {10, 0.1, 0.99}, {1e4, 1e4, 0.5}};
  struct Fd {
    double f, d1, d2;
  };
  const std::vector<Fd> fs = {{0.5, 1, 8}, {13.2, 1, 8}, {40, 2, 12}, {2.1, 3, 116}, {100, 1, 8}, {0.01, 5, 5}};
  struct Tq {
    double p, nu;
  };
  const std::vector<Tq> ts = {{0.975, 1}, {0.975, 2}, {0.975, 4}, {0.975, 9}, {0.995, 29}, {0.6, 100}, {0.025, 4}};
  test::ScratchDir dir("stats");
  std::string script = "from scipy.special import betainc\nfrom scipy.stats import f, t\n";
  for (const auto& c : beta) script += "print(repr(float(betainc(*" + py_list({c.a, c.b, c.x}) + "))))\n";
  for (const auto& c : fs)
    script += "print(repr(float(f.cdf(" + std::to_string(c.f) + "," + std::to_string(c.d1) + "," + std::to_string(c.d2) +
              "))), repr(float(f.sf(" + std::to_string(c.f) + "," + std::to_string(c.d1) + "," + std::to_string(c.d2) + "))))\n";
  for (const auto& c : ts)
    script += "print(repr(float(t.ppf(" + std::to_string(c.p) + "," + std::to_string(c.nu) + "))))\n";
  const std::vector<double> ref = numbers(python(dir, script));
  ASSERT_EQ(ref.size(), beta.size() + 2 * fs.size() + ts.size()) << python(dir, script);
  std::size_t i = 0;
  for (const auto& c : beta)
    expect_close(regularized_incomplete_beta(c.a, c.b, c.x), ref[i++], 1e-9,
                 "I_x(a, b) at a=" + std::to_string(c.a) + " b=" + std::to_string(c.b) + " x=" + std::to_string(c.x));
  for (const auto& c : fs) {
    expect_close(f_cdf(c.f, c.d1, c.d2), ref[i++], 1e-9, "F cdf at " + std::to_string(c.f));
    expect_close(f_sf(c.f, c.d1, c.d2), ref[i++], 1e-9, "F sf at " + std::to_string(c.f));
  }
  for (const auto& c : ts) expect_close(t_quantile(c.p, c.nu), ref[i++], 1e-9, "t quantile at " + std::to_string(c.p));
}

TEST(Stats, EdgeCasesNeedNoReference) {
  EXPECT_TRUE(std::isnan(regularized_incomplete_beta(-1, 1, 0.5)));
  EXPECT_TRUE(std::isnan(regularized_incomplete_beta(1, 1, 1.5)));
  EXPECT_EQ(regularized_incomplete_beta(2, 3, 0), 0.0);
  EXPECT_EQ(regularized_incomplete_beta(2, 3, 1), 1.0);
  EXPECT_NEAR(regularized_incomplete_beta(1, 1, 0.25), 0.25, 1e-15);  // the uniform distribution
  EXPECT_NEAR(t_quantile(0.975, 1), 12.706204736174707, 1e-9);       // Cauchy: tan(0.475 pi)
  // One group, or one value per group: no ANOVA.
  EXPECT_FALSE(one_way_anova({{1, 2, 3}}).valid);
  EXPECT_FALSE(one_way_anova({{1}, {2}}).valid);
  EXPECT_FALSE(one_way_anova({{1, 1}, {1, 1}}).valid);  // no variance at all
  // Empty groups are left out, as if absent.
  const Anova with_empty = one_way_anova({{1, 2, 3}, {}, {4, 5, 7}});
  const Anova without = one_way_anova({{1, 2, 3}, {4, 5, 7}});
  EXPECT_EQ(with_empty.f, without.f);
  EXPECT_EQ(with_empty.df_between, 1);
  // Identical runs inside each group but different groups: certain.
  const Anova certain = one_way_anova({{1, 1, 1}, {2, 2, 2}});
  EXPECT_TRUE(certain.valid);
  EXPECT_TRUE(std::isinf(certain.f));
  EXPECT_EQ(certain.p, 0.0);
  const std::vector<double> v = {1, 2, 3, 4, 5};
  const MeanCi m = mean_ci(v);
  EXPECT_EQ(m.mean, 3.0);
  EXPECT_NEAR(m.sd, std::sqrt(2.5), 1e-15);
  EXPECT_NEAR(m.half, 2.7764451051977987 * std::sqrt(2.5) / std::sqrt(5.0), 1e-9);
  const std::vector<double> one = {4};
  EXPECT_EQ(mean_ci(one).half, 0.0);
}

}  // namespace
