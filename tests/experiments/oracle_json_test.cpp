#include "experiments/oracle.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <limits>

namespace fras::experiments {
namespace {

OracleEnvironment environment_with_a_pair() {
  OracleEnvironment e;
  e.seed = 7;
  e.threshold = 0.7;
  prediction::OracleResult& r = e.result;
  r.best_under_limit = 0.55;
  r.best_under_limit_outcome.candidate = {Arm::psm1, BlockId{2, 3}, PullTrajectory::tilt20};
  r.best_under_limit_outcome.force_n = 0.51;
  r.best_under_limit_outcome.limit_reached = true;
  r.best_any = std::numeric_limits<double>::quiet_NaN();
  r.candidates = 196;
  r.pairs = 9;
  r.best_both_arms = 0.8;
  r.best_both_arms_outcome.candidate = {Arm::psm1, BlockId{2, 3}, PullTrajectory::tilt20};
  r.best_both_arms_outcome.partner =
      prediction::Candidate{Arm::psm2, BlockId{5, 2}, PullTrajectory::pull_move};
  r.best_both_arms_outcome.visibility = 0.8;
  r.best_both_arms_outcome.force_n = 0.42;
  return e;
}

TEST(OracleJson, ThePairAndItsPartnerSurviveTheRoundTrip) {
  const OracleEnvironment e = environment_with_a_pair();
  const OracleEnvironment back = oracle_from_json(oracle_json(e));
  EXPECT_EQ(back.result.pairs, 9);
  EXPECT_DOUBLE_EQ(back.result.best_both_arms, 0.8);
  ASSERT_TRUE(back.result.best_both_arms_outcome.partner.has_value());
  EXPECT_EQ(back.result.best_both_arms_outcome.partner->block, (BlockId{5, 2}));
  EXPECT_EQ(back.result.best_both_arms_outcome.partner->arm, Arm::psm2);
  EXPECT_EQ(back.result.best_both_arms_outcome.partner->trajectory, PullTrajectory::pull_move);
  EXPECT_FALSE(back.result.best_under_limit_outcome.partner.has_value());
  const auto j = nlohmann::json::parse(oracle_json(e));
  EXPECT_TRUE(j.at("both_arms_raise_the_limit").get<bool>());  // 80 % > 55 %
}

TEST(OracleJson, TheCampaignCountsWhereBothArmsRaiseTheLimitAndExposeTheRoi) {
  OracleEnvironment raised = environment_with_a_pair();
  OracleEnvironment not_raised = environment_with_a_pair();
  not_raised.seed = 8;
  not_raised.result.best_under_limit = 0.9;
  const auto j = nlohmann::json::parse(oracle_campaign_json({raised, not_raised}));
  EXPECT_DOUBLE_EQ(j.at("exposable_under_limit").get<double>(), 0.5);
  EXPECT_DOUBLE_EQ(j.at("both_arms_raise_the_limit").get<double>(), 0.5);
  EXPECT_DOUBLE_EQ(j.at("exposable_with_both_arms").get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(j.at("best_with_both_arms_mean").get<double>(), 0.85);
}

}  // namespace
}  // namespace fras::experiments
