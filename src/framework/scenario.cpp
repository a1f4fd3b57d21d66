#include "framework/scenario.hpp"

#include "core/errors.hpp"
#include "core/rng.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <numeric>

namespace fras::framework {

namespace {

/// One AP layout: round(f · N²) distinct blocks (partial Fisher–Yates shuffle), a disc in each.
std::vector<AttachmentPatch> draw_attachments(const Config& config, const Environment& env, Rng& rng) {
  const int n = config.awareness.grid;
  const double block_x = config.tissue.size_mm[0] / n;
  const double block_y = config.tissue.size_mm[1] / n;
  const double radius = config.attachments.patch_radius_mm;
  if (2.0 * radius > std::min(block_x, block_y)) {
    throw InputError(
        fmt::format("attachments.patch_radius_mm: expected a disc no larger than a block (radius at "
                    "most {:.3g} mm on the {}×{} grid of {:.3g} × {:.3g} mm blocks), got {:g}",
                    0.5 * std::min(block_x, block_y), n, n, block_x, block_y, radius));
  }
  std::vector<int> blocks(static_cast<std::size_t>(n * n));
  std::iota(blocks.begin(), blocks.end(), 0);
  const auto count = static_cast<std::size_t>(std::lround(config.attachments.fraction * n * n));
  for (std::size_t k = 0; k < count; ++k) {
    const std::size_t pick = k + rng.below(blocks.size() - k);
    std::swap(blocks[k], blocks[pick]);
  }
  std::vector<AttachmentPatch> patches;
  for (std::size_t k = 0; k < count; ++k) {
    const int i = blocks[k] % n, j = blocks[k] / n;
    const double x0 = env.x_min_mm + i * block_x, y0 = env.y_min_mm + j * block_y;
    AttachmentPatch patch;
    patch.block = {i + 1, j + 1};
    patch.radius_mm = radius;
    // The whole disc lies inside its block.
    patch.centre_mm = Vec3(rng.uniform(x0 + radius, x0 + block_x - radius),
                           rng.uniform(y0 + radius, y0 + block_y - radius), 0.0);
    patches.push_back(patch);
  }
  std::sort(patches.begin(), patches.end(),
            [](const AttachmentPatch& a, const AttachmentPatch& b) { return a.block < b.block; });
  return patches;
}

}  // namespace

Environment make_environment(const Config& config, std::uint64_t seed) {
  constexpr int kLayouts = 100, kRoiDraws = 1000;
  Environment env;
  env.seed = seed;
  env.x_max_mm = 0.5 * config.tissue.size_mm[0];
  env.x_min_mm = -env.x_max_mm;
  env.y_max_mm = 0.5 * config.tissue.size_mm[1];
  env.y_min_mm = -env.y_max_mm;
  const double margin = config.roi.margin_mm;
  const double clearance = config.roi.attachment_clearance_mm;

  Rng rng(seed * 0x9E3779B97F4A7C15ULL + 0x5DEECE66DULL);
  // A layout that leaves no admissible ROI position is redrawn from the same stream, so the
  // environment stays a function of the seed alone.
  for (int layout = 0; layout < kLayouts; ++layout) {
    env.attachments = draw_attachments(config, env, rng);
    for (int attempt = 0; attempt < kRoiDraws; ++attempt) {
      const Vec3 roi(rng.uniform(env.x_min_mm + margin, env.x_max_mm - margin),
                     rng.uniform(env.y_min_mm + margin, env.y_max_mm - margin), 0.0);
      const bool clear =
          std::none_of(env.attachments.begin(), env.attachments.end(), [&](const AttachmentPatch& p) {
            const double gap = (roi - p.centre_mm).head<2>().norm() - p.radius_mm;
            return clearance > 0 ? gap < clearance : gap <= 0;
          });
      if (clear) {
        env.roi_mm = roi;
        return env;
      }
    }
  }
  throw InputError(
      fmt::format("seed {}: no ROI position {} mm inside the tissue edges and {} mm clear of every "
                  "attachment disc in {} layouts (attachments.fraction = {}, roi.attachment_clearance_mm)",
                  seed, margin, clearance, kLayouts, config.attachments.fraction));
}

std::string describe(const Environment& environment) {
  std::string out = fmt::format(
      "environment of seed {}: ROI at ({:.1f}, {:.1f}) mm; {} attachment points:", environment.seed,
      environment.roi_mm.x(), environment.roi_mm.y(), environment.attachments.size());
  for (const AttachmentPatch& p : environment.attachments) {
    out += fmt::format(" {}@({:.0f},{:.0f})", block_label(p.block), p.centre_mm.x(), p.centre_mm.y());
  }
  return out;
}

const char* to_string(ScenarioKind kind) {
  switch (kind) {
    case ScenarioKind::standard: return "standard";
    case ScenarioKind::ignore_aps: return "ignore_aps";
    case ScenarioKind::nolimit: return "nolimit";
  }
  return "?";
}

ScenarioKind parse_scenario(const std::string& name, const std::string& argument) {
  for (ScenarioKind kind : {ScenarioKind::standard, ScenarioKind::ignore_aps, ScenarioKind::nolimit}) {
    if (name == to_string(kind)) return kind;
  }
  throw InputError(
      fmt::format("{}: expected one of standard, ignore_aps, nolimit, got '{}'", argument, name));
}

Config scenario_config(Config config, ScenarioKind kind) {
  switch (kind) {
    case ScenarioKind::standard: break;
    case ScenarioKind::ignore_aps: config.reasoner.ignore_aps_first_grasp = true; break;
    case ScenarioKind::nolimit:
      // ε = ∞ shows the forces that would have been applied; for the same reason the safety
      // monitor only counts there (shadow mode) instead of stopping the pull.
      config.force.limit_n = 0.0;
      config.safety.react = false;
      break;
  }
  return config;
}

}  // namespace fras::framework
