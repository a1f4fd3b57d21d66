#include "framework/trace.hpp"

#include "core/errors.hpp"
#include "framework/record.hpp"
#include "sim/simulation.hpp"

#include <fmt/format.h>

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
void ObserverList::on_lookahead(double t_s, int done, int total) {
  for (EpisodeObserver* o : observers_) o->on_lookahead(t_s, done, total);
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

void JsonlRecorder::record_surface(const sim::TissueSimulation& tissue) {
  tissue_ = &tissue;
  surface_ = std::make_unique<TopSurface>(top_surface(tissue.mesh()));
  if (started_) write_mesh();
}

void JsonlRecorder::write_mesh() {
  last_surface_ = encode_surface(*surface_, tissue_->positions_mm());
  out_ << mesh_line(*surface_, last_surface_) << '\n';
}

void JsonlRecorder::on_start(const Config& c, ScenarioKind s, const Environment& e, int nodes, int tets) {
  out_ << start_line(c, s, e, nodes, tets) << '\n';
  started_ = true;
  if (tissue_) write_mesh();
}

void JsonlRecorder::on_plan(double t_s, const std::string& trigger, const Context& context,
                            const std::string& words, const Plan& plan) {
  out_ << plan_line(t_s, trigger, context, words, plan) << '\n';
}

void JsonlRecorder::on_action_start(double t_s, const Action& action, const Vec3& target_mm) {
  out_ << action_start_line(t_s, action, target_mm) << '\n';
}

void JsonlRecorder::on_action_end(double t_s, const Action& action, const std::string& outcome) {
  out_ << action_end_line(t_s, action, outcome) << '\n';
}

void JsonlRecorder::on_tick(const TickRecord& t) {
  std::string surface;
  std::array<std::vector<int>, 2> grasped;
  bool grasp_changed = false;
  if (tissue_) {
    // Positions only when the quantised surface changed: reaches over a resting tissue add none.
    surface = encode_surface(*surface_, tissue_->positions_mm());
    if (surface == last_surface_)
      surface.clear();
    else
      last_surface_ = surface;
    for (Arm arm : kArms) {
      const auto a = static_cast<std::size_t>(arm_index(arm));
      grasped[a] = surface_vertices(*surface_, tissue_->grasped_nodes(arm));
      grasp_changed = grasp_changed || grasped[a] != last_grasped_[a];
    }
    if (grasp_changed) last_grasped_ = grasped;
  }
  out_ << tick_line(t, surface, grasped, grasp_changed) << '\n';
}

void JsonlRecorder::on_end(const EpisodeResult& result) {
  out_ << end_line(result) << '\n';
}

}  // namespace fras::framework
