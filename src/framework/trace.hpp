#pragma once
/// What the supervising surgeon sees: the loop reports every planning call (context and plan
/// with its explanation), every action's start and end, and each control tick to observers.
/// TextTrace prints the interpretable trace; JsonlRecorder writes every tick for replay.

#include "core/context.hpp"
#include "core/plan.hpp"
#include "framework/episode_result.hpp"
#include "framework/scenario.hpp"

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

namespace fras::sim {
class TissueSimulation;
}

namespace fras::framework {

struct TopSurface;

/// One control tick of the loop.
struct TickRecord {
  int tick = 0;
  double t_s = 0.0;
  std::array<Vec3, 2> tip_mm{Vec3::Zero(), Vec3::Zero()};  ///< measured tool tips, tissue frame
  std::array<double, 2> jaw_deg{0.0, 0.0};
  std::array<double, 2> tool_force_n{0.0, 0.0};
  double max_node_force_n = 0.0;
  double visibility = 0.0;
  std::string action;            ///< ASP atom of the action being executed, "" when idle
  double action_progress = 0.0;  ///< 0…1
  double lift_mm = 0.0;          ///< active arm's height above where the action started
  int newton_iterations = 0;
  double sim_ms = 0.0;
  int context_id = -1;  ///< index of the last context reported through on_plan
};

class EpisodeObserver {
 public:
  virtual ~EpisodeObserver() = default;
  virtual void on_start(const Config& /*config*/, ScenarioKind /*scenario*/,
                        const Environment& /*environment*/, int /*nodes*/, int /*tets*/) {}
  /// A planning call: why it was made, the context (typed and in words) and the plan.
  virtual void on_plan(double /*t_s*/, const std::string& /*trigger*/, const Context& /*context*/,
                       const std::string& /*context_in_words*/, const Plan& /*plan*/) {}
  virtual void on_action_start(double /*t_s*/, const Action& /*action*/, const Vec3& /*target_mm*/) {}
  virtual void on_action_end(double /*t_s*/, const Action& /*action*/, const std::string& /*outcome*/) {}
  virtual void on_tick(const TickRecord& /*tick*/) {}
  virtual void on_end(const EpisodeResult& /*result*/) {}
  /// The predictive strategy's look-ahead before a planning call: `done` of its `total` candidates
  /// simulated so far (0 when it starts). Called from the look-ahead's threads, one call at a time,
  /// while the loop waits for it.
  virtual void on_lookahead(double /*t_s*/, int /*done*/, int /*total*/) {}
};

/// Forwards to several observers.
class ObserverList final : public EpisodeObserver {
 public:
  void add(EpisodeObserver* observer) { observers_.push_back(observer); }
  void on_start(const Config& c, ScenarioKind s, const Environment& e, int nodes, int tets) override;
  void on_plan(double t_s, const std::string& trigger, const Context& context, const std::string& words,
               const Plan& plan) override;
  void on_action_start(double t_s, const Action& action, const Vec3& target_mm) override;
  void on_action_end(double t_s, const Action& action, const std::string& outcome) override;
  void on_tick(const TickRecord& tick) override;
  void on_end(const EpisodeResult& result) override;
  void on_lookahead(double t_s, int done, int total) override;

 private:
  std::vector<EpisodeObserver*> observers_;
};

/// The human-readable trace: planning calls in full; during pull and move, tool force and ROI
/// visibility every 5 mm of lift (or 2 s), unless quiet.
class TextTrace final : public EpisodeObserver {
 public:
  explicit TextTrace(std::FILE* out, bool quiet = false) : out_(out), quiet_(quiet) {}
  void on_start(const Config& c, ScenarioKind s, const Environment& e, int nodes, int tets) override;
  void on_plan(double t_s, const std::string& trigger, const Context& context, const std::string& words,
               const Plan& plan) override;
  void on_action_start(double t_s, const Action& action, const Vec3& target_mm) override;
  void on_action_end(double t_s, const Action& action, const std::string& outcome) override;
  void on_tick(const TickRecord& tick) override;
  void on_end(const EpisodeResult& result) override;

 private:
  std::FILE* out_;
  bool quiet_;
  double force_limit_n_ = 0.0;
  double last_report_lift_mm_ = -1e9;
  double last_report_t_s_ = -1e9;
  bool reporting_ = false;
};

/// Every tick, context and plan as JSON lines in the format of framework/record.hpp. Writes to
/// PATH.part; commit() renames it to PATH, so an episode that fails leaves nothing half-written
/// under PATH.
class JsonlRecorder final : public EpisodeObserver {
 public:
  /// @throws InputError if the file cannot be opened.
  explicit JsonlRecorder(std::filesystem::path path);
  ~JsonlRecorder() override;
  JsonlRecorder(const JsonlRecorder&) = delete;
  JsonlRecorder& operator=(const JsonlRecorder&) = delete;
  void commit();
  /// Also record the tissue's top surface (a mesh line after the start line, positions in the ticks
  /// that changed them, the grasped vertices when they change); before or after on_start; `tissue`
  /// must outlive the episode.
  void record_surface(const sim::TissueSimulation& tissue);

  void on_start(const Config& c, ScenarioKind s, const Environment& e, int nodes, int tets) override;
  void on_plan(double t_s, const std::string& trigger, const Context& context, const std::string& words,
               const Plan& plan) override;
  void on_action_start(double t_s, const Action& action, const Vec3& target_mm) override;
  void on_action_end(double t_s, const Action& action, const std::string& outcome) override;
  void on_tick(const TickRecord& tick) override;
  void on_end(const EpisodeResult& result) override;

 private:
  std::filesystem::path path_;
  std::filesystem::path part_;
  std::ofstream out_;
  bool committed_ = false;
  void write_mesh();

  bool started_ = false;
  const sim::TissueSimulation* tissue_ = nullptr;
  std::unique_ptr<TopSurface> surface_;
  std::string last_surface_;
  std::array<std::vector<int>, 2> last_grasped_;
};

}  // namespace fras::framework
