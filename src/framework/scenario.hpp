#pragma once
/// The scenarios of the paper's evaluation (§IV-A: standard, ignore_aps, nolimit) and its random
/// environments (§IV; docs/architecture.md, "Modelling choices"):
/// per seed, a fraction f of the N×N blocks each holds one attachment-point disc at a random
/// point, and the ROI lies on the support under the tissue, at least `roi.margin_mm` inside the
/// edges and `roi.attachment_clearance_mm` clear of every disc (default: the P_close radius, so
/// no attached tissue lies among the points that measure visibility; a layout with no such
/// position is redrawn from the same random stream). The environment depends only on the seed and the config,
/// not on the scenario, so standard, ignore_aps and nolimit run on the same tissues (§IV-A).

#include "core/config.hpp"
#include "core/types.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace fras::framework {

/// The three evaluation settings of §IV-A.
enum class ScenarioKind {
  standard,    ///< A/B: grasp away from APs; lateral move if the force limit stops the pull
  ignore_aps,  ///< C: first grasp ignores APs; re-grasp when the force limit trips
  nolimit,     ///< A with ε = ∞: the forces that would have been applied
};
const char* to_string(ScenarioKind kind);
/// @throws InputError for an unknown name, naming `argument` (the CLI flag or the Python argument).
ScenarioKind parse_scenario(const std::string& name, const std::string& argument = "--scenario");
/// The config an episode of this scenario runs with (ignore_aps sets the first-grasp flag,
/// nolimit sets force.limit_n = 0 and puts the safety monitor in shadow mode).
Config scenario_config(Config config, ScenarioKind kind);

/// One attachment point: a disc on the tissue's bottom face (z = 0), tissue frame, mm.
struct AttachmentPatch {
  BlockId block;           ///< the grid block that holds it
  Vec3 centre_mm;          ///< z = 0
  double radius_mm = 5.0;  ///< configured radius, clamped to half the smaller block side
};

struct Environment {
  std::uint64_t seed = 0;
  Vec3 roi_mm = Vec3::Zero();  ///< p_ROI on the support, z = 0
  std::vector<AttachmentPatch> attachments;
  double x_min_mm = 0, x_max_mm = 0, y_min_mm = 0, y_max_mm = 0;  ///< tissue extent at rest
};

/// Draws the environment for `seed`. Blocks use the awareness grid N over the box extent
/// (tissue.size_mm, centred at the origin).
/// @throws InputError if no ROI position satisfies the margin and the clearance in 100 layouts.
Environment make_environment(const Config& config, std::uint64_t seed);

/// One line per patch and the ROI, for the trace.
std::string describe(const Environment& environment);

}  // namespace fras::framework
