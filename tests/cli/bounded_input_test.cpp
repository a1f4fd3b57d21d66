// Every input ends in bounded time: physical parameters outside their ranges are one error line
// naming the key, the range and why; within them, every episode ends (the solver's per-tick
// budget turns a tick without equilibrium into a safe stop with a complete result).

#include "cli_helpers.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <string>
#include <utility>
#include <vector>

namespace fras::test {
namespace {

// A coarse tissue and a short pull keep each episode to a fraction of a second.
const std::string kShort =
    " --quiet --json --seed 5 --set tissue.element_mm=20 --set awareness.grid=3 --set solver.threads=1"
    " --set motion.pull_height_mm=10";

TEST(CliBoundedInput, ExtremeModuliAreRefusedWithTheRangeAndWhy) {
  for (const char* value : {"1e-6", "1e9"}) {
    const CliResult r = run_cli(std::string("run --seed 5 --set tissue.young_modulus_kpa=") + value);
    EXPECT_EQ(r.exit_code, 2) << value;
    EXPECT_EQ(line_count(r.err), 1) << r.err;
    EXPECT_NE(
        r.err.find("tissue.young_modulus_kpa: expected a number in [0.1, 5000] (kPa: soft tissue spans"),
        std::string::npos)
        << r.err;
    EXPECT_TRUE(r.out.empty()) << "nothing runs: " << r.out;
  }
}

TEST(CliBoundedInput, EveryPhysicalKeyOutsideItsRangeIsRefused) {
  for (const auto& [key, value] :
       std::vector<std::pair<std::string, std::string>>{{"tissue.poisson_ratio", "0.4999"},
                                                        {"tissue.density_kg_m3", "1e7"},
                                                        {"tissue.gravity_m_s2", "1e4"},
                                                        {"tissue.size_mm", "[1e6,120,5]"},
                                                        {"attachments.spring_stiffness_n_m", "1e12"},
                                                        {"grasp.spring_stiffness_n_m", "0.001"}}) {
    const CliResult r = run_cli("config --set " + key + "=" + value);
    EXPECT_EQ(r.exit_code, 2) << key;
    EXPECT_EQ(line_count(r.err), 1) << r.err;
    EXPECT_NE(r.err.find(key + ": expected "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(" ("), std::string::npos) << "the reason for the range: " << r.err;
  }
}

TEST(CliBoundedInput, EachPhysicalKeyAtBothEndsOfItsRangeEnds) {
  const std::vector<std::pair<std::string, std::vector<std::string>>> sweep{
      {"tissue.young_modulus_kpa", {"0.1", "5000"}},
      {"tissue.poisson_ratio", {"0", "0.49"}},
      {"tissue.density_kg_m3", {"500", "2500"}},
      {"tissue.gravity_m_s2", {"0", "100"}},
      {"attachments.spring_stiffness_n_m", {"10", "1000000"}},
      {"grasp.spring_stiffness_n_m", {"10", "1000000"}},
  };
  for (const auto& [key, values] : sweep) {
    for (const std::string& value : values) {
      std::string extra = " --set " + key + "=" + value;
      if (key.rfind("attachments.", 0) == 0) extra += " --set attachments.model=spring";
      if (key.rfind("grasp.", 0) == 0) extra += " --set grasp.model=spring";
      const CliResult r = run_cli("run" + kShort + extra);
      ASSERT_TRUE(r.exit_code == 0 || r.exit_code == 3) << key << "=" << value << ": " << r.err;
      const nlohmann::json result = last_json_line(r.out);
      EXPECT_FALSE(result["end_reason"].get<std::string>().empty()) << key << "=" << value;
    }
  }
}

TEST(CliBoundedInput, ATickPastItsBudgetIsASafeStopWithACompleteResult) {
  // The budget is checked between Newton solves: with one iteration per solve and one in all, the
  // first tick (settling the tissue under gravity) cannot converge before the budget is spent.
  const CliResult r = run_cli(
      "run" + kShort + " --set solver.tick_budget_newton_iterations=1 --set solver.max_newton_iterations=1");
  EXPECT_EQ(r.exit_code, 3) << r.err;
  const nlohmann::json result = last_json_line(r.out);
  const std::string reason = result["end_reason"];
  EXPECT_EQ(reason.rfind("safe stop: solver_failure: tick ", 0), 0u) << reason;
  EXPECT_NE(reason.find("no equilibrium within the budget"), std::string::npos) << reason;
  EXPECT_TRUE(result["safe_stop"].get<bool>());
  EXPECT_GT(result["ticks"].get<int>(), 0);
}

}  // namespace
}  // namespace fras::test
