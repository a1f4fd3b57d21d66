#pragma once
/// The ASP task reasoner (§III-B.1): a driver of clingo's C++ API over the knowledge base in asp/.
/// One Reasoner lives for a whole episode and is called for the initial plan and every re-plan.

#include "core/config.hpp"
#include "core/context.hpp"
#include "core/plan.hpp"

#include <filesystem>
#include <memory>
#include <string>

namespace fras::reasoner {

/// Which knowledge base: fras's (asp/*.lp) or the paper's encoding as a baseline
/// (asp/baseline/paper.lp), to time the paper's decision problem.
enum class Encoding { fras, paper };

const char* to_string(Encoding encoding);
/// @throws InputError for a name other than fras or paper.
Encoding encoding_from_string(const std::string& name);

/// The knowledge base folder: the environment variable FRAS_ASP_DIR, else find_data_dir("asp")
/// (an installed share/fras/asp next to libfras, the source tree's asp/, the configured prefix).
std::filesystem::path default_asp_dir();

/// The facts the knowledge base reads for `context`: context_to_asp(context, cap) plus
/// ap_distance_sum/2 (the paper's objective value per block).
std::string context_facts(const Context& context, const ReasonerConfig& config);

/// Writes context_facts to `path` with a comment header, so that `fras plan --context path` and
/// `clingo asp/*.lp path` plan for it. @throws InputError when the file cannot be written.
void write_context_file(const std::filesystem::path& path, const Context& context,
                        const ReasonerConfig& config);

/// Reads the facts of an exported context file as `fras plan --context` does, without planning:
/// ground facts only, grid(N) with N in 1..64 and every block of the grid. @returns N.
/// @throws InputError naming what is wrong (the line of a statement that is not a ground fact).
int check_context_facts(const std::string& facts);

class Reasoner {
 public:
  /// Loads the knowledge base once. @throws InputError when asp_dir lacks the .lp files or the
  /// config is out of range (clearance_cap_mm in [0, 255], deadline_ms > 0, max_horizon in [1, 64]).
  explicit Reasoner(const ReasonerConfig& config, Encoding encoding = Encoding::fras,
                    std::filesystem::path asp_dir = default_asp_dir());
  ~Reasoner();
  Reasoner(Reasoner&&) noexcept;
  Reasoner& operator=(Reasoner&&) noexcept;

  /// Plans from the observed context: the shortest plan to a visible ROI (horizon grown one step
  /// at a time up to max_horizon), optimal for the grasp preference at that horizon, or the best
  /// found when deadline_ms runs out (optimal = false). Never throws for an unsolvable context:
  /// status no_plan with the reason.
  /// @throws InputError for a context without blocks or with a grid that does not match N×N.
  Plan plan(const Context& context);

  /// The actions executable in `context` (fras's encoding only): those the knowledge base lets the
  /// first step of a plan take (their pre-conditions hold, no executability constraint forbids
  /// them), read as clingo's brave consequences of asp/agent/executable.lp without goal or
  /// objective. Sorted by arm, kind, block; each with step 0 and no reason.
  /// @throws InputError as plan(), or for the paper's encoding.
  std::vector<Action> executable_actions(const Context& context);

  /// Plans for the facts of an exported context file, verbatim (fras plan --context).
  /// @throws InputError when the facts do not parse or lack grid/1 and block/1.
  Plan plan_asp(const std::string& facts);

  /// Returns once the Control of the next plan is prepared. With reasoner.prepare_ahead (fras's
  /// encoding), a Control holding the loaded knowledge base, with check(0) and
  /// the first 4 steps already ground (asp/prepared.lp), is built in a background thread after each
  /// plan, while the arms move; the next plan then grounds only base with the observation and
  /// solves (a plan that finds none ready builds its own). plan-bench calls this before timing a
  /// re-plan, as an episode's motion gives that time; without prepare_ahead it returns at once.
  void await_prepared();
  /// Milliseconds the last background preparation took (0 when none ran).
  double last_prepare_ms() const;

  Encoding encoding() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace fras::reasoner
