#include "framework/world.hpp"

#include "core/errors.hpp"
#include "sim/mesh/mesh.hpp"
#include "sim/mesh/mesh_io.hpp"

#include <fmt/format.h>

#include <algorithm>

namespace fras::framework {

namespace {

std::vector<sim::AttachmentDisc> discs_of(const Environment& environment) {
  std::vector<sim::AttachmentDisc> discs;
  for (const AttachmentPatch& p : environment.attachments) discs.push_back({p.centre_mm, p.radius_mm});
  return discs;
}

sim::TetMesh tissue_mesh(const TissueConfig& tissue) {
  return tissue.mesh.empty() ? sim::make_box_mesh(tissue) : sim::read_mesh(tissue.mesh);
}

}  // namespace

World::World(const Config& config, const Environment& environment, std::unique_ptr<robot::ArmPair> arms)
    : tick_s_(config.motion.tick_s),
      roi_mm_(environment.roi_mm),
      arms_(arms ? std::move(arms)
                 : std::make_unique<robot::SimulatedArmPair>(config.robot, config.tissue.size_mm)),
      tissue_(config, tissue_mesh(config.tissue), discs_of(environment)) {}

std::optional<std::string> World::tick(Arm arm, const Vec3& tip_mm, double jaw_deg) {
  const robot::CommandResult moved = arms_->servo_tip(arm, tip_mm);
  if (!moved) return moved.reason;
  constexpr double kDegToRad = 3.14159265358979323846 / 180.0;
  const robot::CommandResult jaw = arms_->arm(arm).jaw().servo_jp(jaw_deg * kDegToRad);
  if (!jaw) return jaw.reason;
  advance();
  return std::nullopt;
}

void World::idle_tick() {
  advance();
}

void World::advance() {
  // The tick's commands have left: while the tick elapses the tissue does what needs no reading
  // (its rest state before the first tick, its new matrix pattern after a grasp or a release), so
  // that over a robot link the time from the tick's readings to the next command is the solve's.
  tissue_.prepare();
  arms_->advance(tick_s_);
  if (fail_next_solve_) {
    fail_next_solve_ = false;
    throw SimulationError(
        fmt::format("tick {}: no equilibrium found (injected FE non-convergence)", tissue_.tick() + 1));
  }
  const std::array<Vec3, 2> tips{arms_->tip_mm(Arm::psm1), arms_->tip_mm(Arm::psm2)};
  for (Arm arm : kArms) {
    // A remote arm's reading may be invalid (NaN): the tissue does not follow it, and the safety
    // monitor names the reading (non_finite).
    if (!tips[static_cast<std::size_t>(arm_index(arm))].allFinite())
      throw SimulationError(
          fmt::format("tick {}: {}'s measured tool tip is not finite: the tissue was not moved",
                      tissue_.tick() + 1, arm_name(arm)));
  }
  tissue_.step({tips[0], tips[1]});
}

double World::tissue_top_z_mm() const {
  double top = 0.0;
  for (int node : tissue_.top_nodes()) top = std::max(top, tissue_.position_mm(node).z());
  return top;
}

}  // namespace fras::framework
