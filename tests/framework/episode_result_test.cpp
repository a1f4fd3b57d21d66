#include "framework/episode_result.hpp"

#include "core/errors.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <string>
#include <utility>
#include <vector>

namespace fras::framework {
namespace {

TEST(EpisodeResult, JsonRoundTrips) {
  EpisodeResult r;
  r.seed = 17;
  r.scenario = ScenarioKind::ignore_aps;
  r.visible = true;
  r.visibility = 0.93;
  r.replans = {{ReplanKind::regrasp, 12.5, "force limit during pull"}, {ReplanKind::lateral, 20.0, "x"}};
  r.max_tool_force_n = 0.61;
  r.plan_ms = {0.4, 0.2};
  r.ticks = 900;
  r.sim_ms_per_tick = 1.5;
  r.wall_s = 2.0;
  r.episode_s = 45.0;
  r.end_reason = "ROI exposed";
  r.force_curve = {{0.0, 0.1}, {1.0, 0.2}};
  const EpisodeResult back = episode_from_json(to_json(r, true));
  EXPECT_EQ(to_json(back, true), to_json(r, true));
  EXPECT_TRUE(back.replanned(ReplanKind::regrasp));
  EXPECT_TRUE(back.replanned(ReplanKind::lateral));
  EXPECT_FALSE(back.replanned(ReplanKind::other));
}

TEST(EpisodeResult, MalformedJsonIsInputError) {
  EXPECT_THROW(episode_from_json("{\"seed\": 1}"), InputError);
  EXPECT_THROW(episode_from_json("not json"), InputError);
}

// The fuzz target found that a float where an integer belongs (ticks 1e300) reached nlohmann's
// get<int>(), a float-to-int cast out of range (undefined behaviour). Every integer field is now
// checked to be an integer JSON number in range, and anything else is one InputError.
TEST(EpisodeResult, IntegerFieldsRejectFloatsNegativesAndOverflow) {
  EpisodeResult r;
  r.hazard_ticks = {{"force", 2}};
  const nlohmann::json good = nlohmann::json::parse(to_json(r, true));
  const auto with = [&](const std::string& key, const nlohmann::json& value) {
    nlohmann::json j = good;
    j[key] = value;
    return j.dump();
  };
  EXPECT_NO_THROW(episode_from_json(good.dump()));
  for (const auto& [key, value] :
       std::vector<std::pair<std::string, nlohmann::json>>{{"ticks", 1e300},
                                                           {"ticks", 2.5},
                                                           {"ticks", -1},
                                                           {"ticks", 4294967296LL},
                                                           {"safety_violations", 1e300},
                                                           {"seed", -1},
                                                           {"seed", 1e30},
                                                           {"hazard_ticks", nlohmann::json{{"force", 1e300}}},
                                                           {"hazard_ticks", nlohmann::json::array({1, 2})}}) {
    SCOPED_TRACE(key + " = " + value.dump());
    EXPECT_THROW(episode_from_json(with(key, value)), InputError);
  }
  try {
    episode_from_json(with("ticks", 1e300));
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "episode JSON: \"ticks\" must be an integer in [0, 2147483647], found 1e+300");
  }
}

}  // namespace
}  // namespace fras::framework
