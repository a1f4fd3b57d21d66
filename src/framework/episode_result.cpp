#include "framework/episode_result.hpp"

#include "core/errors.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdint>
#include <limits>

namespace fras::framework {

namespace {

// A count of an episode line (ticks, violations). nlohmann's get<int>() casts a float such as
// 1e300 to int, which is undefined behaviour; here only an integer JSON number in [0, INT_MAX] is read.
int episode_count(const nlohmann::json& value, const std::string& key) {
  constexpr int kMax = std::numeric_limits<int>::max();
  const bool fits =
      value.is_number_unsigned()
          ? value.get<std::uint64_t>() <= static_cast<std::uint64_t>(kMax)
          : value.is_number_integer() && value.get<std::int64_t>() >= 0 && value.get<std::int64_t>() <= kMax;
  if (!fits)
    throw InputError(
        fmt::format("episode JSON: \"{}\" must be an integer in [0, {}], found {}", key, kMax, value.dump()));
  return static_cast<int>(value.get<std::int64_t>());
}

std::uint64_t seed_field(const nlohmann::json& j) {
  const nlohmann::json& value = j.at("seed");
  if (!value.is_number_unsigned())
    throw InputError(
        fmt::format("episode JSON: \"seed\" must be an integer in [0, 2^64-1], found {}", value.dump()));
  return value.get<std::uint64_t>();
}

}  // namespace

bool EpisodeResult::replanned(ReplanKind kind) const {
  return std::any_of(replans.begin(), replans.end(), [kind](const Replan& r) { return r.kind == kind; });
}

std::string to_json(const EpisodeResult& result, bool with_curve) {
  nlohmann::json replans = nlohmann::json::array();
  for (const Replan& r : result.replans) {
    replans.push_back({{"kind", to_string(r.kind)}, {"t_s", r.t_s}, {"trigger", r.trigger}});
  }
  nlohmann::json j = {{"seed", result.seed},
                      {"scenario", to_string(result.scenario)},
                      {"visible", result.visible},
                      {"visibility", result.visibility},
                      {"replans", replans},
                      {"max_tool_force_N", result.max_tool_force_n},
                      {"plan_ms", result.plan_ms},
                      {"ticks", result.ticks},
                      {"sim_ms_per_tick", result.sim_ms_per_tick},
                      {"wall_s", result.wall_s},
                      {"episode_s", result.episode_s},
                      {"end_reason", result.end_reason},
                      {"faults", result.faults},
                      {"safety_violations", result.safety_violations},
                      {"safe_stop", result.safe_stop},
                      {"safety_hazard", result.safety_hazard},
                      {"max_true_force_N", result.max_true_force_n},
                      {"max_strain", result.max_strain},
                      {"safety_ms_per_tick", result.safety_ms_per_tick},
                      {"hazard_ticks", result.hazard_ticks}};
  if (!result.lookahead_ms.empty()) j["lookahead_ms"] = result.lookahead_ms;
  if (!result.prediction_checks.empty()) {
    nlohmann::json checks = nlohmann::json::array();
    for (const PredictionCheck& c : result.prediction_checks) {
      checks.push_back({{"predicted_visibility", c.predicted_visibility},
                        {"executed_visibility", c.executed_visibility},
                        {"predicted_force_N", c.predicted_force_n},
                        {"executed_force_N", c.executed_force_n}});
    }
    j["prediction_checks"] = checks;
  }
  if (with_curve) j["force_curve"] = result.force_curve;
  return j.dump();
}

EpisodeResult episode_from_json(const std::string& text) {
  EpisodeResult r;
  try {
    const nlohmann::json j = nlohmann::json::parse(text);
    r.seed = seed_field(j);
    r.scenario = parse_scenario(j.at("scenario").get<std::string>());
    r.visible = j.at("visible").get<bool>();
    r.visibility = j.at("visibility").get<double>();
    for (const auto& replan : j.at("replans")) {
      Replan item;
      const std::string kind = replan.at("kind").get<std::string>();
      item.kind = kind == "lateral"   ? ReplanKind::lateral
                  : kind == "regrasp" ? ReplanKind::regrasp
                                      : ReplanKind::other;
      item.t_s = replan.at("t_s").get<double>();
      item.trigger = replan.at("trigger").get<std::string>();
      r.replans.push_back(item);
    }
    r.max_tool_force_n = j.at("max_tool_force_N").get<double>();
    r.plan_ms = j.at("plan_ms").get<std::vector<double>>();
    r.ticks = episode_count(j.at("ticks"), "ticks");
    r.sim_ms_per_tick = j.at("sim_ms_per_tick").get<double>();
    r.wall_s = j.at("wall_s").get<double>();
    r.episode_s = j.at("episode_s").get<double>();
    r.end_reason = j.at("end_reason").get<std::string>();
    r.faults = j.value("faults", std::string());
    if (j.contains("safety_violations"))
      r.safety_violations = episode_count(j.at("safety_violations"), "safety_violations");
    r.safe_stop = j.value("safe_stop", false);
    r.safety_hazard = j.value("safety_hazard", std::string());
    r.max_true_force_n = j.value("max_true_force_N", 0.0);
    r.max_strain = j.value("max_strain", 0.0);
    r.safety_ms_per_tick = j.value("safety_ms_per_tick", 0.0);
    if (j.contains("hazard_ticks")) {
      const nlohmann::json& per_hazard = j.at("hazard_ticks");
      if (!per_hazard.is_object()) throw InputError("episode JSON: \"hazard_ticks\" must be an object");
      for (const auto& [hazard, ticks] : per_hazard.items())
        r.hazard_ticks[hazard] = episode_count(ticks, "hazard_ticks." + hazard);
    }
    if (j.contains("lookahead_ms")) r.lookahead_ms = j.at("lookahead_ms").get<std::vector<double>>();
    if (j.contains("prediction_checks")) {
      for (const auto& c : j.at("prediction_checks")) {
        r.prediction_checks.push_back(
            {c.at("predicted_visibility").get<double>(), c.at("executed_visibility").get<double>(),
             c.at("predicted_force_N").get<double>(), c.at("executed_force_N").get<double>()});
      }
    }
    if (j.contains("force_curve"))
      r.force_curve = j.at("force_curve").get<std::vector<std::array<double, 2>>>();
  } catch (const nlohmann::json::exception& e) {
    throw InputError(fmt::format("episode JSON: {}", e.what()));
  }
  return r;
}

}  // namespace fras::framework
