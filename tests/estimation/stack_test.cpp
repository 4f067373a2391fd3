// The documented stack need of the map (estimation/README.md, "Fixed memory"): fit, refresh
// and the PM utility at the largest size (M = 256) run in a thread with a 4 MiB stack (g++
// needs 2 MiB, clang++ 3 MiB; sanitizers enlarge frames, so their builds get 16 MiB).
#include "estimation/eigen_config.hpp"

#include <gtest/gtest.h>
#include <pthread.h>

#include <cstddef>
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
  double utility = 0.0;
};

void* run_job(void* p) {
  auto* job = static_cast<Job*>(p);
  job->fitted = job->map->fit(EvaluationBudget(3)).fitted && job->map->refresh();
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
}

}  // namespace
}  // namespace commap::estimation
