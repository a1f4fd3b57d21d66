#include "experiments/campaign.hpp"
#include "experiments/statistics.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

namespace fras::experiments {
namespace {

using framework::EpisodeResult;
using framework::ReplanKind;

// A cheap stand-in episode whose figures are a fixed function of the seed, so that the
// scheduling and the statistics can be checked exactly.
EpisodeResult fake_episode(std::uint64_t seed) {
  EpisodeResult r;
  r.seed = seed;
  r.visibility = 0.5 + 0.1 * static_cast<double>(seed % 5);  // 0.5 … 0.9
  r.visible = r.visibility >= 0.7;
  r.max_tool_force_n = static_cast<double>(seed);
  if (seed % 3 == 0) r.replans.push_back({ReplanKind::lateral, 1.0, "force limit"});
  if (seed % 4 == 0) r.replans.push_back({ReplanKind::regrasp, 2.0, "force limit"});
  return r;
}

TEST(Campaign, ResultsInSeedOrderWhateverTheThreads) {
  std::vector<std::uint64_t> seeds;
  for (std::uint64_t s = 10; s < 40; ++s) seeds.push_back(s);
  const auto one = run_episodes(seeds, 1, fake_episode);
  const auto four = run_episodes(seeds, 4, fake_episode);
  ASSERT_EQ(one.size(), seeds.size());
  for (std::size_t k = 0; k < seeds.size(); ++k) {
    EXPECT_EQ(one[k].seed, seeds[k]);
    EXPECT_EQ(framework::to_json(one[k], true), framework::to_json(four[k], true));
  }
}

TEST(Campaign, ProgressCountsEveryEpisode) {
  int last = 0, calls = 0;
  run_episodes({1, 2, 3, 4, 5}, 2, fake_episode, [&](int done, int total) {
    EXPECT_EQ(total, 5);
    EXPECT_GT(done, last);
    last = done;
    ++calls;
  });
  EXPECT_EQ(calls, 5);
  EXPECT_EQ(last, 5);
}

TEST(Campaign, EpisodeErrorStopsTheCampaign) {
  auto failing = [](std::uint64_t seed) -> EpisodeResult {
    if (seed == 3) throw std::runtime_error("seed 3 failed");
    return fake_episode(seed);
  };
  EXPECT_THROW(run_episodes({1, 2, 3, 4}, 2, failing), std::runtime_error);
}

TEST(Campaign, SummaryStatistics) {
  const auto results = run_episodes({1, 2, 3, 4, 5, 6}, 1, fake_episode);
  const ScenarioSummary s = summarize(framework::ScenarioKind::standard, results, 1.5);
  EXPECT_EQ(s.episodes, 6);
  // visibilities 0.6 0.7 0.8 0.9 0.5 0.6 → success (≥ 0.7): 3 of 6
  EXPECT_DOUBLE_EQ(s.success_rate, 0.5);
  EXPECT_NEAR(s.visibility_mean, 4.1 / 6, 1e-12);
  EXPECT_EQ(s.replans_lateral, 2);  // seeds 3, 6
  EXPECT_EQ(s.replans_regrasp, 1);  // seed 4
  EXPECT_DOUBLE_EQ(s.max_force_mean_n, 3.5);
  EXPECT_NEAR(s.max_force_std_n, 1.8708286933869707, 1e-12);  // sample std of 1..6
  EXPECT_DOUBLE_EQ(s.max_force_peak_n, 6.0);
  EXPECT_DOUBLE_EQ(s.wall_s, 1.5);
}

TEST(Statistics, MeanAndSampleStdWithTheirEdgeCases) {
  const MeanStd none = mean_std({});
  EXPECT_EQ(none.mean, 0.0);
  EXPECT_EQ(none.stddev, 0.0);
  const std::vector<double> one{4.0};
  EXPECT_EQ(mean_std(one).mean, 4.0);
  EXPECT_EQ(mean_std(one).stddev, 0.0);
  const std::vector<double> four{1.0, 2.0, 3.0, 4.0};
  EXPECT_DOUBLE_EQ(mean_std(four).mean, 2.5);
  EXPECT_NEAR(mean_std(four).stddev, 1.2909944487358056, 1e-15);  // sqrt(5/3)
}

}  // namespace
}  // namespace fras::experiments
