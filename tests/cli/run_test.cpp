// `fras run` and `fras campaign` as a user runs them: the trace, the JSON contract, --record,
// --out, and their error paths.

#include "cli_helpers.hpp"
#include "test_temp.hpp"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <filesystem>
#include <sstream>

namespace fras::test {
namespace {

std::string fmt_context(std::size_t k) {
  std::string n = std::to_string(k);
  return "context_" + std::string(3 - std::min<std::size_t>(3, n.size()), '0') + n + ".lp";
}

TEST(CliRun, TraceShowsContextPlanAndActionsThenJson) {
  const CliResult r = run_cli("run --scenario standard --seed 3 --json");
  ASSERT_TRUE(r.exit_code == 0 || r.exit_code == 3) << r.err;
  for (const char* text :
       {"planning: initial plan", "context (what the system believes)", "plan (", "start reach(",
        "end   reach(", "start grasp(", "start pull(", "tool force", "ROI visibility", "── end:"}) {
    EXPECT_NE(r.out.find(text), std::string::npos) << text << "\n" << r.out;
  }
  const nlohmann::json j = last_json_line(r.out);
  for (const char* key : {"seed", "scenario", "visible", "visibility", "replans", "max_tool_force_N",
                          "plan_ms", "ticks", "sim_ms_per_tick", "wall_s", "end_reason"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["seed"], 3);
  EXPECT_EQ(j["scenario"], "standard");
  EXPECT_EQ(r.exit_code, j["visible"].get<bool>() ? 0 : 3);
}

TEST(CliRun, RecordWritesEveryTickAsJsonLinesAndVtkSeries) {
  const auto path = fras::test::temp_path("fras_cli_run.jsonl");
  const auto vtk = fras::test::temp_path("fras_cli_run_vtk");
  std::filesystem::remove(path);
  std::filesystem::remove_all(vtk);
  const CliResult r =
      run_cli("run --seed 2 --quiet --json --record '" + path.string() + "' --vtk '" + vtk.string() + "'");
  ASSERT_TRUE(r.exit_code == 0 || r.exit_code == 3) << r.err;
  const nlohmann::json result = last_json_line(r.out);
  std::istringstream lines(slurp(path));
  std::string line;
  int ticks = 0, plans = 0, starts = 0;
  std::string first_type, last_type;
  while (std::getline(lines, line)) {
    const nlohmann::json j = nlohmann::json::parse(line);
    const std::string type = j.at("type");
    if (first_type.empty()) first_type = type;
    last_type = type;
    if (type == "tick") {
      ++ticks;
      EXPECT_EQ(j.at("tick").get<int>(), ticks);
      EXPECT_EQ(j.at("tip_mm").size(), 2u);
      EXPECT_EQ(j.at("tool_force_N").size(), 2u);
      EXPECT_TRUE(j.contains("visibility"));
      EXPECT_FALSE(j.at("action").get<std::string>().empty());
    } else if (type == "plan") {
      ++plans;
      EXPECT_NE(j.at("context_asp").get<std::string>().find("grid(7)."), std::string::npos);
      EXPECT_TRUE(j.contains("explanation"));
    } else if (type == "action_start") {
      ++starts;
    }
  }
  EXPECT_EQ(first_type, "start");
  EXPECT_EQ(last_type, "end");
  EXPECT_EQ(ticks, result["ticks"].get<int>());
  EXPECT_EQ(plans, static_cast<int>(result["plan_ms"].size()));
  EXPECT_GE(starts, 3);
  EXPECT_FALSE(std::filesystem::exists(path.string() + ".part"));
  // One VTU per tick that moved the tissue, listed in the PVD time series for ParaView.
  const std::string pvd = slurp(vtk / "tissue.pvd");
  int vtus = 0;
  for (const auto& entry : std::filesystem::directory_iterator(vtk))
    vtus += entry.path().extension() == ".vtu";
  EXPECT_GT(vtus, 10);
  int listed = 0;
  for (std::size_t at = pvd.find("<DataSet"); at != std::string::npos; at = pvd.find("<DataSet", at + 1))
    ++listed;
  EXPECT_EQ(listed, vtus);
}

TEST(CliRun, ExportedContextsPlanAsTheLoopDid) {
  const auto dir = fras::test::temp_path("fras_cli_contexts");
  const auto record = fras::test::temp_path("fras_cli_contexts.jsonl");
  const CliResult r =
      run_cli("run --seed 2 --quiet --set tissue.element_mm=10 --set awareness.grid=5 --export-context '" +
              dir.string() + "' --record '" + record.string() + "'");
  ASSERT_TRUE(r.exit_code == 0 || r.exit_code == 3) << r.err;
  std::vector<nlohmann::json> plans;
  std::istringstream lines(slurp(record));
  for (std::string line; std::getline(lines, line);) {
    const nlohmann::json j = nlohmann::json::parse(line);
    if (j["type"] == "plan") plans.push_back(j);
  }
  ASSERT_GE(plans.size(), 2u);
  for (std::size_t k = 0; k < plans.size(); ++k) {
    const auto file = dir / fmt_context(k + 1);
    ASSERT_TRUE(std::filesystem::exists(file)) << file;
    // The exported context plans, with the same settings, as the loop's planning call did.
    const CliResult plan = run_cli("plan --json --set awareness.grid=5 --context '" + file.string() + "'");
    ASSERT_TRUE(plan.exit_code == 0 || plan.exit_code == 3) << plan.err;
    const nlohmann::json planned = last_json_line(plan.out);
    std::vector<std::string> exported, looped;
    for (const auto& a : planned["actions"])
      exported.push_back(a[0].get<std::string>() + " " + a[1].get<std::string>() +
                         (a.size() == 4 ? " " + a[2].get<std::string>() : ""));
    for (const auto& a : plans[k]["actions"])
      looped.push_back(a["name"].get<std::string>() + " " + a["arm"].get<std::string>() +
                       (a.contains("block") ? " b(" + std::to_string(a["block"][0].get<int>()) + "," +
                                                  std::to_string(a["block"][1].get<int>()) + ")"
                                            : ""));
    EXPECT_EQ(exported, looped) << file;
    EXPECT_EQ(planned["status"], plans[k]["status"]) << file;
  }
}

TEST(CliRun, UnknownScenarioIsBadInput) {
  const CliResult r = run_cli("run --scenario fast --seed 1");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(line_count(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("--scenario"), std::string::npos) << r.err;
}

TEST(CliRun, UnwritableRecordIsBadInputAndRunsNothing) {
  const CliResult r = run_cli("run --seed 1 --record /nonexistent/dir/run.jsonl");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--record"), std::string::npos) << r.err;
  EXPECT_EQ(r.out.find("planning"), std::string::npos) << r.out;
}

TEST(CliSim, HangingBlockWithoutSupportCarriesItsWeight) {
  // A setup that used to fail: a 20 × 20 × 5 mm block, no support, no AP, grasped at its top centre and
  // lifted 30 mm: it hangs from the tool, which carries its weight at every tick.
  const CliResult r = run_cli(
      "sim --grasp 0,0 --lift 30 --set 'tissue.size_mm=[20,20,5]' --set tissue.element_mm=2.5 --set "
      "tissue.support=false --set attachments.fraction=0 --set roi.margin_mm=5 --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = last_json_line(r.out);
  const double weight_n = 1000.0 * 9.81 * 20e-3 * 20e-3 * 5e-3;
  ASSERT_EQ(j.at("tool_force_N").size(), 30u);
  for (const auto& f : j.at("tool_force_N")) EXPECT_NEAR(f.get<double>(), weight_n, 0.01 * weight_n);
}

TEST(CliSim, NothingHoldingTheTissueIsBadInput) {
  // Unsupported, no AP, and the grasp off the tissue catches nothing: no equilibrium exists. The
  // grasp off the tissue is refused first, naming the nearest tissue.
  const CliResult r = run_cli("sim --grasp 80,80 --lift 5 --set tissue.support=false");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("--grasp 80,80: no tissue within"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("nearest top-surface node"), std::string::npos) << r.err;
}

TEST(CliCampaign, SummaryJsonAndOneLinePerEpisode) {
  const auto path = fras::test::temp_path("fras_cli_campaign.jsonl");
  std::filesystem::remove(path);
  const CliResult r = run_cli("campaign --scenario standard --episodes 2 --seed0 5 --jobs 2 --json --out '" +
                              path.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const nlohmann::json j = last_json_line(r.out);
  ASSERT_EQ(j["scenarios"].size(), 1u);
  const nlohmann::json& s = j["scenarios"][0];
  for (const char* key :
       {"episodes", "success_rate", "visibility_mean", "visibility_std", "replans_lateral", "replans_regrasp",
        "max_force_mean_N", "max_force_std_N", "max_force_peak_N", "wall_s"}) {
    EXPECT_TRUE(s.contains(key)) << key;
  }
  EXPECT_EQ(s["episodes"], 2);
  std::istringstream lines(slurp(path));
  std::string line;
  std::vector<int> seeds;
  while (std::getline(lines, line)) seeds.push_back(nlohmann::json::parse(line).at("seed").get<int>());
  EXPECT_EQ(seeds, (std::vector<int>{5, 6}));
}

TEST(CliCampaign, BadArgumentsAreBadInput) {
  EXPECT_EQ(run_cli("campaign --episodes 0").exit_code, 2);
  EXPECT_EQ(run_cli("campaign --scenario everything --episodes 1").exit_code, 2);
  const CliResult r = run_cli("campaign --episodes 1 --out /nonexistent/dir/x.jsonl");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--out"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace fras::test
