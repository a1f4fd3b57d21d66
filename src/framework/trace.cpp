#include "framework/trace.hpp"

#include "core/errors.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <cmath>

namespace fras::framework {

// --- ObserverList -----------------------------------------------------------------------

void ObserverList::on_start(const Config& c, ScenarioKind s, const Environment& e, int nodes, int tets) {
  for (EpisodeObserver* o : observers_) o->on_start(c, s, e, nodes, tets);
}
void ObserverList::on_plan(double t_s, const std::string& trigger, const Context& context,
                           const std::string& words, const Plan& plan) {
  for (EpisodeObserver* o : observers_) o->on_plan(t_s, trigger, context, words, plan);
}
void ObserverList::on_action_start(double t_s, const Action& action, const Vec3& target_mm) {
  for (EpisodeObserver* o : observers_) o->on_action_start(t_s, action, target_mm);
}
void ObserverList::on_action_end(double t_s, const Action& action, const std::string& outcome) {
  for (EpisodeObserver* o : observers_) o->on_action_end(t_s, action, outcome);
}
void ObserverList::on_tick(const TickRecord& tick) {
  for (EpisodeObserver* o : observers_) o->on_tick(tick);
}
void ObserverList::on_end(const EpisodeResult& result) {
  for (EpisodeObserver* o : observers_) o->on_end(result);
}

// --- TextTrace --------------------------------------------------------------------------

namespace {

const char* status_text(const Plan& plan) {
  switch (plan.status) {
    case PlanStatus::found:
      return plan.optimal ? "optimal" : "best found before the deadline, not proven optimal";
    case PlanStatus::goal_reached: return "goal already reached: empty plan";
    case PlanStatus::no_plan: return "no plan";
  }
  return "?";
}

std::string objective_text(const std::vector<long long>& objective) {
  std::string out;
  for (std::size_t k = 0; k < objective.size(); ++k) out += (k ? ", " : "") + std::to_string(objective[k]);
  return "[" + out + "]";
}

}  // namespace

void TextTrace::on_start(const Config& c, ScenarioKind s, const Environment& e, int nodes, int tets) {
  force_limit_n_ = c.force.limit_n;
  fmt::print(out_, "fras episode · scenario {} · seed {}\n", to_string(s), e.seed);
  fmt::print(
      out_,
      "tissue {:g} × {:g} × {:g} mm, {} (E = {:g} kPa, ν = {:g}), FE mesh {} nodes / {} tets; grid {}×{}\n",
      c.tissue.size_mm[0], c.tissue.size_mm[1], c.tissue.size_mm[2], fras::to_string(c.tissue.material),
      c.tissue.young_modulus_kpa, c.tissue.poisson_ratio, nodes, tets, c.awareness.grid, c.awareness.grid);
  fmt::print(out_, "force limit ε = {}, visibility threshold δ = {:g}%\n",
             c.force.limit_n > 0
                 ? fmt::format("{:g} N on the {} force", c.force.limit_n,
                               c.force.measure == ForceMeasure::tool       ? "tool"
                               : c.force.measure == ForceMeasure::max_node ? "max nodal"
                                                                           : "most loaded AP disc's")
                 : std::string("none"),
             100 * c.awareness.visibility_threshold);
  fmt::print(out_, "{}\n", describe(e));
  std::fflush(out_);
}

void TextTrace::on_plan(double t_s, const std::string& trigger, const Context& /*context*/,
                        const std::string& words, const Plan& plan) {
  fmt::print(out_, "\n── t = {:.2f} s · planning: {} ──\n", t_s, trigger);
  fmt::print(out_, "context (what the system believes):\n");
  std::size_t start = 0;
  while (start < words.size()) {
    const std::size_t end = words.find('\n', start);
    fmt::print(out_, "  {}\n",
               words.substr(start, end == std::string::npos ? std::string::npos : end - start));
    if (end == std::string::npos) break;
    start = end + 1;
  }
  fmt::print(out_, "plan ({}; {:.2f} ms: ground {:.2f} ms, solve {:.2f} ms; objective {}):\n",
             status_text(plan), plan.total_ms, plan.ground_ms, plan.solve_ms, objective_text(plan.objective));
  if (plan.status == PlanStatus::no_plan) fmt::print(out_, "  reason: {}\n", plan.reason);
  for (const std::string& line : plan.explanation) fmt::print(out_, "  {}\n", line);
  std::fflush(out_);
}

void TextTrace::on_action_start(double t_s, const Action& action, const Vec3& target_mm) {
  fmt::print(out_, "[{:7.2f} s] start {}", t_s, action_atom(action));
  if (action.kind == ActionKind::reach || action.kind == ActionKind::move ||
      action.kind == ActionKind::pull) {
    fmt::print(out_, " → target ({:.1f}, {:.1f}, {:.1f}) mm", target_mm.x(), target_mm.y(), target_mm.z());
  }
  fmt::print(out_, "\n");
  reporting_ = action.kind == ActionKind::pull || action.kind == ActionKind::move;
  last_report_lift_mm_ = -1e9;
  last_report_t_s_ = t_s;
  std::fflush(out_);
}

void TextTrace::on_action_end(double t_s, const Action& action, const std::string& outcome) {
  fmt::print(out_, "[{:7.2f} s] end   {}: {}\n", t_s, action_atom(action), outcome);
  reporting_ = false;
  std::fflush(out_);
}

void TextTrace::on_tick(const TickRecord& tick) {
  if (quiet_ || !reporting_) return;
  if (std::abs(tick.lift_mm - last_report_lift_mm_) < 5.0 - 1e-9 && tick.t_s - last_report_t_s_ < 2.0 - 1e-9)
    return;
  last_report_lift_mm_ = tick.lift_mm;
  last_report_t_s_ = tick.t_s;
  const double force = std::max(tick.tool_force_n[0], tick.tool_force_n[1]);
  fmt::print(
      out_,
      "[{:7.2f} s]   lift {:5.1f} mm · tool force {:.3f} N{} · max nodal force {:.3f} N · ROI visibility "
      "{:5.1f}%\n",
      tick.t_s, tick.lift_mm, force,
      force_limit_n_ > 0 ? fmt::format(" ({:.0f}% of ε)", 100 * force / force_limit_n_) : std::string(),
      tick.max_node_force_n, 100 * tick.visibility);
}

void TextTrace::on_end(const EpisodeResult& r) {
  fmt::print(out_, "\n── end: {} ──\n", r.end_reason);
  fmt::print(out_,
             "ROI visibility {:.1f}% ({}), {} re-plan(s), max tool force {:.3f} N, {} ticks ({:.1f} s "
             "simulated) in {:.2f} s wall, FE {:.2f} ms per tick\n",
             100 * r.visibility, r.visible ? "exposed" : "not exposed", r.replans.size(), r.max_tool_force_n,
             r.ticks, r.episode_s, r.wall_s, r.sim_ms_per_tick);
  std::fflush(out_);
}

// --- JsonlRecorder ----------------------------------------------------------------------

namespace {

nlohmann::json vec(const Vec3& v) {
  return {v.x(), v.y(), v.z()};
}

nlohmann::json action_json(const Action& a) {
  nlohmann::json j = {{"name", to_string(a.kind)}, {"arm", arm_name(a.arm)}, {"step", a.step}};
  if (a.block) j["block"] = {a.block->i, a.block->j};
  return j;
}

}  // namespace

JsonlRecorder::JsonlRecorder(std::filesystem::path path) : path_(std::move(path)) {
  part_ = path_;
  part_ += ".part";
  out_.open(part_);
  if (!out_) throw InputError(fmt::format("--record {}: cannot open for writing", path_.string()));
}

JsonlRecorder::~JsonlRecorder() {
  if (!committed_) {
    out_.close();
    std::error_code ignored;
    std::filesystem::remove(part_, ignored);
  }
}

void JsonlRecorder::commit() {
  out_.close();
  std::filesystem::rename(part_, path_);
  committed_ = true;
}

void JsonlRecorder::on_start(const Config& c, ScenarioKind s, const Environment& e, int nodes, int tets) {
  nlohmann::json aps = nlohmann::json::array();
  for (const AttachmentPatch& p : e.attachments) {
    aps.push_back(
        {{"block", {p.block.i, p.block.j}}, {"centre_mm", vec(p.centre_mm)}, {"radius_mm", p.radius_mm}});
  }
  out_ << nlohmann::json{{"type", "start"},
                         {"scenario", to_string(s)},
                         {"seed", e.seed},
                         {"roi_mm", vec(e.roi_mm)},
                         {"attachments", aps},
                         {"nodes", nodes},
                         {"tets", tets},
                         {"grid", c.awareness.grid},
                         {"tick_s", c.motion.tick_s},
                         {"force_limit_N", c.force.limit_n}}
              .dump()
       << '\n';
}

void JsonlRecorder::on_plan(double t_s, const std::string& trigger, const Context& context,
                            const std::string& words, const Plan& plan) {
  nlohmann::json actions = nlohmann::json::array();
  for (const Action& a : plan.actions) actions.push_back(action_json(a));
  out_ << nlohmann::json{{"type", "plan"},
                         {"t_s", t_s},
                         {"trigger", trigger},
                         {"context_asp", context_to_asp(context, 1000000)},
                         {"context_text", words},
                         {"visibility", context.visibility},
                         {"status", plan.status == PlanStatus::found          ? "found"
                                    : plan.status == PlanStatus::goal_reached ? "goal_reached"
                                                                              : "no_plan"},
                         {"reason", plan.reason},
                         {"actions", actions},
                         {"explanation", plan.explanation},
                         {"objective", plan.objective},
                         {"optimal", plan.optimal},
                         {"plan_ms", plan.total_ms}}
              .dump()
       << '\n';
}

void JsonlRecorder::on_action_start(double t_s, const Action& action, const Vec3& target_mm) {
  out_ << nlohmann::json{{"type", "action_start"},
                         {"t_s", t_s},
                         {"action", action_json(action)},
                         {"target_mm", vec(target_mm)}}
              .dump()
       << '\n';
}

void JsonlRecorder::on_action_end(double t_s, const Action& action, const std::string& outcome) {
  out_ << nlohmann::json{{"type", "action_end"},
                         {"t_s", t_s},
                         {"action", action_json(action)},
                         {"outcome", outcome}}
              .dump()
       << '\n';
}

void JsonlRecorder::on_tick(const TickRecord& t) {
  out_ << nlohmann::json{{"type", "tick"},
                         {"tick", t.tick},
                         {"t_s", t.t_s},
                         {"tip_mm", {vec(t.tip_mm[0]), vec(t.tip_mm[1])}},
                         {"jaw_deg", t.jaw_deg},
                         {"tool_force_N", t.tool_force_n},
                         {"max_node_force_N", t.max_node_force_n},
                         {"visibility", t.visibility},
                         {"action", t.action},
                         {"action_progress", t.action_progress},
                         {"lift_mm", t.lift_mm},
                         {"newton_iterations", t.newton_iterations},
                         {"sim_ms", t.sim_ms},
                         {"context_id", t.context_id}}
              .dump()
       << '\n';
}

void JsonlRecorder::on_end(const EpisodeResult& result) {
  out_ << "{\"type\":\"end\",\"result\":" << to_json(result, false) << "}\n";
}

}  // namespace fras::framework
