#pragma once
/// The supervisor's console, model side: what the page shows and the hold the supervisor has on
/// the loop (the paper's Fig. 2: "the context and the plan can be monitored by an expert human
/// supervisor"). A Console observes an episode (framework::EpisodeObserver) and keeps
///   - the event log: every line of the episode record (framework/record.hpp) in order, plus the
///     supervisor's own events ("control", "review", "verdict"), streamed to every page;
///   - the latest top-surface positions, sent to each page at most ~30 times a second (a slow
///     page loses surface frames, never the loop's time);
///   - the state of the current tick for GET /api/state.
/// As the loop's EpisodeControl it holds the episode while paused, runs single ticks, paces the
/// loop at X × real time, aborts it, and makes each plan wait for approval in approval mode.
/// The loop calls the observer and control methods on its thread; the server calls the rest on
/// its threads; all of them are safe to call concurrently.

#include "framework/episode.hpp"
#include "framework/record.hpp"
#include "framework/trace.hpp"

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace fras::sim {
class TissueSimulation;
}

namespace fras::console {

struct ConsoleOptions {
  double pace = 1.0;           ///< loop speed, × real time (simulated s per wall s); 0 = as fast as possible
  bool start_paused = false;   ///< hold before the first tick until resumed
  bool approve_plans = false;  ///< every plan waits for approve / reject
};

/// The answer to a control command: HTTP status (200 done, 400 unknown command, 409 not possible
/// now) and a message for the supervisor.
struct CommandResult {
  int status = 200;
  std::string message;
};

/// Where one page is in the stream.
struct StreamCursor {
  std::size_t next_event = 0;
  std::uint64_t surface_seq = 0;
  std::chrono::steady_clock::time_point last_surface{};
};

class Console final : public framework::EpisodeObserver, public framework::EpisodeControl {
 public:
  explicit Console(ConsoleOptions options);
  /// A replay: the lines of a record (framework::read_record), nothing to control.
  /// @throws InputError if a line lacks what the console needs.
  static std::unique_ptr<Console> replay(std::vector<std::string> record_lines);
  ~Console() override;

  /// The tissue whose top surface is shown; call before the episode starts; it must outlive it.
  void attach(const sim::TissueSimulation& tissue);
  /// Ctrl-C: checked every tick and while waiting; set from a signal handler.
  void set_interrupt_flag(const std::atomic<bool>* interrupted) { interrupted_ = interrupted; }

  // --- the loop's thread ----------------------------------------------------------------
  void on_start(const Config& c, framework::ScenarioKind s, const framework::Environment& e, int nodes,
                int tets) override;
  void on_plan(double t_s, const std::string& trigger, const Context& context, const std::string& words,
               const Plan& plan) override;
  void on_action_start(double t_s, const Action& action, const Vec3& target_mm) override;
  void on_action_end(double t_s, const Action& action, const std::string& outcome) override;
  void on_tick(const framework::TickRecord& tick) override;
  void on_end(const framework::EpisodeResult& result) override;
  bool before_tick(int tick, double t_s) override;
  /// A `lookahead` event {t_s, done, total} to the page (live only: not a record line).
  void on_lookahead(double t_s, int done, int total) override;
  /// An abort, a Ctrl-C or a shut-down has come (the look-ahead stops at once on it).
  bool stop_requested() override;
  framework::PlanVerdict review_plan(const Context& context, const Plan& plan) override;

  // --- the server's threads -------------------------------------------------------------
  /// GET /api/state: the current tick's JSON (docs/architecture.md, "The console's HTTP API").
  std::string state_json() const;
  /// GET /api/mesh: the rest top surface {"vertices_mm": [x,y,z,...], "triangles": [a,b,c,...]}.
  std::string mesh_json() const;
  /// POST /api/control: "pause" | "resume" | "step" | "abort" | "approve" | "reject".
  CommandResult command(const std::string& name);
  /// The stream from `cursor` on, as Server-Sent Events text ("data: {json}\n\n" per event), waiting
  /// up to `wait` for something new. `finished` once the episode has ended (or the console is shutting
  /// down) and the page has been sent everything.
  struct StreamChunk {
    std::string text;
    bool finished = false;
  };
  StreamChunk next_events(StreamCursor& cursor, std::chrono::milliseconds wait);
  bool ended() const;
  bool is_replay() const { return replay_; }
  /// Wakes every waiting stream and lets them finish (server stop).
  void shut_down();
  /// Bytes of event text appended so far, and tick events among them (BENCHMARKS.md).
  std::size_t event_bytes() const;
  /// Surface frames encoded so far and their bytes.
  std::size_t surface_frames() const;
  std::size_t surface_bytes() const;

 private:
  void append_locked(std::string line);
  void encode_surface_locked();
  bool interrupted() const { return interrupted_ && interrupted_->load(); }
  /// The episode is to stop: an abort, a Ctrl-C or a shut-down (mutex_ held).
  bool stopping_locked() const { return abort_ || interrupted() || shutting_down_; }

  ConsoleOptions options_;
  bool replay_ = false;
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::vector<std::string> events_;
  std::size_t event_bytes_ = 0;
  const sim::TissueSimulation* tissue_ = nullptr;
  std::unique_ptr<framework::TopSurface> surface_;
  std::string mesh_json_ = "{\"vertices_mm\":[],\"triangles\":[]}";
  // The latest surface: encoded at most every kSurfaceInterval on the loop's thread, and whenever the
  // loop is about to wait (pause, review) or an action ends, so that a held page is up to date.
  std::string surface_event_;
  std::uint64_t surface_seq_ = 0;
  bool surface_dirty_ = false;
  std::chrono::steady_clock::time_point last_encode_{};
  std::size_t surface_frames_ = 0, surface_bytes_ = 0;
  int last_tick_ = 0;
  // State for /api/state.
  std::string state_tick_ = "null";  // the last tick line
  std::string state_plan_ = "null";  // the last plan line
  std::string state_action_;         // atom of the running action, "" idle
  std::string end_reason_;
  double end_wall_s_ = 0.0;  ///< wall time of the episode at its end (a replay: the record's), s
  bool started_ = false, ended_ = false, shutting_down_ = false;
  std::chrono::steady_clock::time_point wall_start_{};
  // Control.
  bool paused_ = false;
  int steps_ = 0;  // single ticks granted while paused
  bool abort_ = false;
  std::optional<std::pair<int, int>> lookahead_;  // done, total of the look-ahead in progress
  bool awaiting_ = false;
  std::optional<framework::PlanVerdict> verdict_;
  std::chrono::steady_clock::time_point pace_wall_origin_{};
  double pace_t_origin_s_ = -1.0;
  const std::atomic<bool>* interrupted_ = nullptr;
};

}  // namespace fras::console
