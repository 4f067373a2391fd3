// The documented stack need of the map (estimation/README.md, "Fixed memory"): a full default
// fit (lengthscale search and the inducing-pair steps with their gradient passes), refresh and
// the PM utility at the largest size (M = 256) run in a thread with a 4 MiB stack (g++ needs
// 2 MiB, clang++ 3 MiB; sanitizers enlarge frames, so their builds get 16 MiB).
#include "estimation/eigen_config.hpp"

#include <gtest/gtest.h>
#include <pthread.h>

#include <cstddef>
#include <cstdint>
#include <memory>

#include "estimation/comm_map.hpp"
#include "tests/estimation/synthetic.hpp"

namespace commap::estimation {
namespace {

#if defined(__SANITIZE_ADDRESS__)
constexpr std::size_t kStack = 16u << 20;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr std::size_t kStack = 16u << 20;
#else
constexpr std::size_t kStack = 4u << 20;
#endif
#else
constexpr std::size_t kStack = 4u << 20;
#endif

struct Job {
  CommMap* map = nullptr;
  bool fitted = false;
  std::uint32_t evaluations = 0;
  double utility = 0.0;
};

// A budget the fit never reaches, so it runs to the end: the search converges and every
// inducing-pair step runs.
constexpr std::uint32_t kUnbounded = 1000;

void* run_job(void* p) {
  auto* job = static_cast<Job*>(p);
  const FitReport rep = job->map->fit(EvaluationBudget(kUnbounded));
  job->evaluations = rep.evaluations;
  job->fitted = rep.fitted && job->map->refresh();
  const LocationPair q{{5, 5}, {30, 12}, 1};
  job->map->pm_utility({&q, 1}, {&job->utility, 1});
  return nullptr;
}

TEST(Stack, LargestMapRunsInAFourMebibyteStack) {
  test::SyntheticWorld w;
  ModelConfig cfg;
  cfg.inducing = kMaxInducing;
  auto map = CommMap::create(cfg);
  for (const auto& r : w.readings(1500, 61)) (void)map->add(r);
  Job job{map.get()};
  pthread_attr_t attr;
  ASSERT_EQ(pthread_attr_init(&attr), 0);
  ASSERT_EQ(pthread_attr_setstacksize(&attr, kStack), 0);
  pthread_t t;
  ASSERT_EQ(pthread_create(&t, &attr, run_job, &job), 0);
  ASSERT_EQ(pthread_join(t, nullptr), 0);
  pthread_attr_destroy(&attr);
  EXPECT_TRUE(job.fitted);
  EXPECT_GT(job.utility, 0.0);
  EXPECT_EQ(map->inducing_count(), kMaxInducing);
  EXPECT_LT(job.evaluations, kUnbounded);
  // The inducing-pair steps ran, all of them: the same fit without them (on this thread) takes
  // exactly two passes (gradient and bound) a step fewer.
  ASSERT_GT(cfg.inducing_steps, 0);
  ModelConfig no_steps = cfg;
  no_steps.inducing_steps = 0;
  auto search_only = CommMap::create(no_steps);
  for (const auto& r : w.readings(1500, 61)) (void)search_only->add(r);
  const FitReport rep = search_only->fit(EvaluationBudget(kUnbounded));
  ASSERT_TRUE(rep.fitted);
  EXPECT_EQ(job.evaluations, rep.evaluations + 2u * static_cast<std::uint32_t>(cfg.inducing_steps));
}

}  // namespace
}  // namespace commap::estimation
