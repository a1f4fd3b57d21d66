#include "console/console.hpp"

#include "core/errors.hpp"
#include "sim/simulation.hpp"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <algorithm>

namespace fras::console {

namespace {

using Clock = std::chrono::steady_clock;

/// A page gets the surface at most this often (30 frames a second).
constexpr auto kSurfaceInterval = std::chrono::milliseconds(33);
/// A wait checks Ctrl-C and shutdown this often.
constexpr auto kPoll = std::chrono::milliseconds(100);
/// At most this much event text per stream write, so that a page that joins late gets the history
/// in pieces and the lock is never held for long.
constexpr std::size_t kChunkBytes = 256 * 1024;

nlohmann::json plan_summary(const Plan& plan) {
  nlohmann::json actions = nlohmann::json::array();
  for (const Action& a : plan.actions) actions.push_back(action_atom(a));
  return actions;
}

}  // namespace

Console::Console(ConsoleOptions options) : options_(options) {
  if (!(options_.pace >= 0.0))
    throw InputError(fmt::format("--pace: expected a number ≥ 0, got {}", options_.pace));
  paused_ = options_.start_paused;
}

Console::~Console() = default;

std::unique_ptr<Console> Console::replay(std::vector<std::string> record_lines) {
  auto console = std::make_unique<Console>(ConsoleOptions{});
  console->replay_ = true;
  console->started_ = true;
  console->ended_ = true;
  for (const std::string& line : record_lines) {
    const nlohmann::json j = nlohmann::json::parse(line);
    const std::string type = j.value("type", "");
    if (type == "mesh") {
      nlohmann::json mesh = j;
      mesh.erase("surface");
      console->mesh_json_ = mesh.dump();
    } else if (type == "tick") {
      console->state_tick_ = line;
      console->state_action_ = j.value("action", "");
    } else if (type == "plan") {
      console->state_plan_ = line;
    } else if (type == "end" && j.contains("result") && j["result"].is_object()) {
      // The record reader checks the lines' types, not the result's fields: read them only as
      // what they must be, so that a foreign record cannot throw here.
      const nlohmann::json& result = j["result"];
      if (result.contains("end_reason") && result["end_reason"].is_string())
        console->end_reason_ = result["end_reason"].get<std::string>();
      if (result.contains("wall_s") && result["wall_s"].is_number())
        console->end_wall_s_ = result["wall_s"].get<double>();
    }
  }
  for (std::string& line : record_lines) console->append_locked(std::move(line));
  return console;
}

void Console::attach(const sim::TissueSimulation& tissue) {
  std::lock_guard lock(mutex_);
  tissue_ = &tissue;
  surface_ = std::make_unique<framework::TopSurface>(framework::top_surface(tissue.mesh()));
  const std::string line =
      framework::mesh_line(*surface_, framework::encode_surface(*surface_, tissue.positions_mm()));
  nlohmann::json mesh = nlohmann::json::parse(line);
  mesh.erase("surface");
  mesh_json_ = mesh.dump();
  append_locked(line);
}

void Console::append_locked(std::string line) {
  event_bytes_ += line.size() + 8;  // "data: " and "\n\n"
  events_.push_back(std::move(line));
  changed_.notify_all();
}

void Console::encode_surface_locked() {
  surface_dirty_ = false;
  if (!tissue_) return;
  nlohmann::json grasped = nlohmann::json::array();
  for (Arm arm : kArms)
    grasped.push_back(framework::surface_vertices(*surface_, tissue_->grasped_nodes(arm)));
  surface_event_ = nlohmann::json{
      {"type", "surface"},
      {"tick", last_tick_},
      {"surface", framework::encode_surface(*surface_, tissue_->positions_mm())},
      {"grasped",
       grasped}}.dump();
  ++surface_seq_;
  ++surface_frames_;
  surface_bytes_ += surface_event_.size() + 8;
  last_encode_ = Clock::now();
  changed_.notify_all();
}

// --- the loop's thread --------------------------------------------------------------------

void Console::on_start(const Config& c, framework::ScenarioKind s, const framework::Environment& e, int nodes,
                       int tets) {
  std::lock_guard lock(mutex_);
  started_ = true;
  wall_start_ = Clock::now();
  append_locked(framework::start_line(c, s, e, nodes, tets));
  if (options_.start_paused) {
    append_locked(
        nlohmann::json{{"type", "control"}, {"command", "pause"}, {"paused", true}, {"t_s", 0.0}}.dump());
  }
}

void Console::on_plan(double t_s, const std::string& trigger, const Context& context,
                      const std::string& words, const Plan& plan) {
  std::string line = framework::plan_line(t_s, trigger, context, words, plan);
  std::lock_guard lock(mutex_);
  state_plan_ = line;
  lookahead_.reset();
  append_locked(std::move(line));
}

void Console::on_action_start(double t_s, const Action& action, const Vec3& target_mm) {
  std::lock_guard lock(mutex_);
  state_action_ = action_atom(action);
  append_locked(framework::action_start_line(t_s, action, target_mm));
}

void Console::on_action_end(double t_s, const Action& action, const std::string& outcome) {
  std::lock_guard lock(mutex_);
  state_action_.clear();
  if (surface_dirty_) encode_surface_locked();
  append_locked(framework::action_end_line(t_s, action, outcome));
}

void Console::on_tick(const framework::TickRecord& tick) {
  std::string line = framework::tick_line(tick, "", {}, false);
  std::lock_guard lock(mutex_);
  last_tick_ = tick.tick;
  state_tick_ = line;
  append_locked(std::move(line));
  surface_dirty_ = true;
  if (Clock::now() - last_encode_ >= kSurfaceInterval) encode_surface_locked();
}

void Console::on_end(const framework::EpisodeResult& result) {
  std::lock_guard lock(mutex_);
  if (surface_dirty_) encode_surface_locked();
  ended_ = true;
  lookahead_.reset();
  end_reason_ = result.end_reason;
  end_wall_s_ = std::chrono::duration<double>(Clock::now() - wall_start_).count();
  paused_ = false;
  append_locked(framework::end_line(result));
}

void Console::on_lookahead(double t_s, int done, int total) {
  std::lock_guard lock(mutex_);
  lookahead_ = {done, total};
  append_locked(nlohmann::json{{"type", "lookahead"}, {"t_s", t_s}, {"done", done}, {"total", total}}.dump());
}

bool Console::stop_requested() {
  std::lock_guard lock(mutex_);
  return stopping_locked();
}

bool Console::before_tick(int /*tick*/, double t_s) {
  std::unique_lock lock(mutex_);
  for (;;) {
    if (stopping_locked()) {
      if (!abort_) {
        abort_ = true;
        append_locked(
            nlohmann::json{{"type", "control"}, {"command", "abort"}, {"t_s", t_s}, {"by", "interrupt"}}
                .dump());
      }
      return false;
    }
    if (paused_ && steps_ == 0) {
      // Held: the page shows the tissue as it is now.
      if (surface_dirty_) encode_surface_locked();
      changed_.wait_for(lock, kPoll);
      pace_t_origin_s_ = -1.0;  // pacing starts again from here after the hold
      continue;
    }
    if (paused_) {
      --steps_;  // a single tick runs at once, unpaced
      return true;
    }
    if (options_.pace <= 0.0) return true;
    // X × real time: tick k is due when (t_k − t_0) / X wall seconds have passed since t_0. A loop
    // that fell behind (a planning call, a slow solve) by more than a tenth of a second does not race
    // to catch up: pacing starts again from now.
    const Clock::time_point now = Clock::now();
    if (pace_t_origin_s_ < 0.0) {
      pace_t_origin_s_ = t_s;
      pace_wall_origin_ = now;
    }
    const auto due =
        pace_wall_origin_ + std::chrono::duration_cast<Clock::duration>(
                                std::chrono::duration<double>((t_s - pace_t_origin_s_) / options_.pace));
    if (now > due + kPoll) {
      pace_t_origin_s_ = t_s;
      pace_wall_origin_ = now;
      return true;
    }
    while (Clock::now() < due && !paused_ && !stopping_locked())
      changed_.wait_until(lock, std::min(due, Clock::now() + kPoll));
    if (!paused_ && !stopping_locked()) return true;
  }
}

framework::PlanVerdict Console::review_plan(const Context& /*context*/, const Plan& plan) {
  if (!options_.approve_plans || plan.status != PlanStatus::found || plan.actions.empty())
    return framework::PlanVerdict::approve;
  std::unique_lock lock(mutex_);
  awaiting_ = true;
  verdict_.reset();
  if (surface_dirty_) encode_surface_locked();
  append_locked(nlohmann::json{{"type", "review"}, {"actions", plan_summary(plan)}}.dump());
  while (!verdict_ && !stopping_locked()) changed_.wait_for(lock, kPoll);
  awaiting_ = false;
  pace_t_origin_s_ = -1.0;
  // An abort during the review lets the plan through: its first tick stops the episode.
  const framework::PlanVerdict verdict = verdict_.value_or(framework::PlanVerdict::approve);
  append_locked(nlohmann::json{{"type", "verdict"},
                               {"verdict", !verdict_                                    ? "abort"
                                           : verdict == framework::PlanVerdict::approve ? "approve"
                                                                                        : "reject"}}
                    .dump());
  return verdict;
}

// --- the server's threads -----------------------------------------------------------------

std::string Console::state_json() const {
  std::lock_guard lock(mutex_);
  const nlohmann::json tick = nlohmann::json::parse(state_tick_);
  const nlohmann::json plan = nlohmann::json::parse(state_plan_);
  nlohmann::json state{
      {"mode", replay_ ? "replay" : "live"},
      {"started", started_},
      {"ended", ended_},
      {"end_reason", end_reason_},
      {"paused", paused_},
      {"awaiting_approval", awaiting_},
      {"approval_mode", options_.approve_plans},
      {"pace", options_.pace},
      {"tick", tick.is_object() ? tick.value("tick", 0) : 0},
      {"t_s", tick.is_object() ? tick.value("t_s", 0.0) : 0.0},
      // The episode's wall time so far, frozen at its end; a replay's is the record's.
      {"wall_s", ended_     ? end_wall_s_
                 : started_ ? std::chrono::duration<double>(Clock::now() - wall_start_).count()
                            : 0.0},
      {"action", state_action_},
      {"action_progress", tick.is_object() ? tick.value("action_progress", 0.0) : 0.0},
      {"visibility", tick.is_object() ? tick.value("visibility", 0.0) : 0.0},
      {"tool_force_N",
       tick.is_object() && tick.contains("tool_force_N") ? tick["tool_force_N"] : nlohmann::json{0.0, 0.0}},
      {"plan", nullptr},
      {"context", nullptr},
      // A look-ahead in progress (before the plan it is for): candidates simulated of all.
      {"lookahead", lookahead_ ? nlohmann::json{{"done", lookahead_->first}, {"total", lookahead_->second}}
                               : nlohmann::json()}};
  if (plan.is_object()) {
    state["plan"] = {{"t_s", plan.value("t_s", 0.0)},
                     {"trigger", plan.value("trigger", "")},
                     {"status", plan.value("status", "")},
                     {"actions", plan.value("actions", nlohmann::json::array())},
                     {"explanation", plan.value("explanation", nlohmann::json::array())},
                     {"predictions", plan.value("predictions", nlohmann::json::array())}};
    state["context"] = {{"text", plan.value("context_text", "")},
                        {"asp", plan.value("context_asp", "")},
                        {"visibility", plan.value("visibility", 0.0)}};
  }
  return state.dump();
}

std::string Console::mesh_json() const {
  std::lock_guard lock(mutex_);
  return mesh_json_;
}

CommandResult Console::command(const std::string& name) {
  static const std::vector<std::string> kCommands{"pause", "resume", "step", "abort", "approve", "reject"};
  if (std::find(kCommands.begin(), kCommands.end(), name) == kCommands.end())
    return {400, fmt::format("unknown command \"{}\": expected pause, resume, step, abort, approve or reject",
                             name.substr(0, 40))};
  std::lock_guard lock(mutex_);
  if (replay_) return {409, "this is a replay: there is no episode to control"};
  if (ended_) return {409, fmt::format("the episode has ended ({})", end_reason_)};
  if (abort_) return {409, "the episode is being aborted"};
  std::string message;
  if (name == "pause") {
    paused_ = true;
    steps_ = 0;
    message = "paused";
  } else if (name == "resume") {
    paused_ = false;
    steps_ = 0;
    message = "running";
  } else if (name == "step") {
    paused_ = true;
    ++steps_;
    message = "one tick, then paused";
  } else if (name == "abort") {
    abort_ = true;
    message = "aborting: motion stops now";
  } else {
    if (!awaiting_ || verdict_) return {409, "no plan is waiting for approval"};
    verdict_ = name == "approve" ? framework::PlanVerdict::approve : framework::PlanVerdict::reject;
    message = name == "approve" ? "plan approved" : "plan rejected: the reasoner re-plans";
  }
  append_locked(
      nlohmann::json{{"type", "control"}, {"command", name}, {"paused", paused_}, {"tick", last_tick_}}
          .dump());
  return {200, message};
}

Console::StreamChunk Console::next_events(StreamCursor& cursor, std::chrono::milliseconds wait) {
  std::unique_lock lock(mutex_);
  const Clock::time_point deadline = Clock::now() + wait;
  auto surface_due = [&](Clock::time_point now) {
    return surface_seq_ != cursor.surface_seq && now - cursor.last_surface >= kSurfaceInterval;
  };
  for (Clock::time_point now = Clock::now();; now = Clock::now()) {
    if (cursor.next_event < events_.size() || surface_due(now) || ended_ || shutting_down_ || now >= deadline)
      break;
    Clock::time_point until = deadline;
    if (surface_seq_ != cursor.surface_seq) until = std::min(until, cursor.last_surface + kSurfaceInterval);
    changed_.wait_until(lock, until);
  }
  StreamChunk chunk;
  while (cursor.next_event < events_.size() && chunk.text.size() < kChunkBytes) {
    chunk.text += "data: ";
    chunk.text += events_[cursor.next_event++];
    chunk.text += "\n\n";
  }
  const Clock::time_point now = Clock::now();
  const bool all_events = cursor.next_event == events_.size();
  // The surface follows the ticks it belongs to; at the end the last one is sent at once.
  if (all_events && surface_seq_ != cursor.surface_seq && (surface_due(now) || ended_)) {
    chunk.text += "data: " + surface_event_ + "\n\n";
    cursor.surface_seq = surface_seq_;
    cursor.last_surface = now;
  }
  chunk.finished = shutting_down_ || (ended_ && all_events && cursor.surface_seq == surface_seq_);
  return chunk;
}

bool Console::ended() const {
  std::lock_guard lock(mutex_);
  return ended_;
}

void Console::shut_down() {
  std::lock_guard lock(mutex_);
  shutting_down_ = true;
  changed_.notify_all();
}

std::size_t Console::event_bytes() const {
  std::lock_guard lock(mutex_);
  return event_bytes_;
}

std::size_t Console::surface_frames() const {
  std::lock_guard lock(mutex_);
  return surface_frames_;
}

std::size_t Console::surface_bytes() const {
  std::lock_guard lock(mutex_);
  return surface_bytes_;
}

}  // namespace fras::console
