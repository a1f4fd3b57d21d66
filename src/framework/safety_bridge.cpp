#include "framework/safety_bridge.hpp"

namespace fras::framework {

safety::ArmTruth arm_truth(const robot::ArmPair& arms, Arm arm) {
  safety::ArmTruth truth;
  const robot::ArmModel& model = arms.model(arm);
  const robot::JointVector q = arms.measured_joints(arm);
  const auto& links = model.kinematics.links();
  for (std::size_t i = 0; i < truth.joints.size(); ++i) {
    truth.joints[i] = q(static_cast<int>(i));
    truth.joint_min[i] = links[i].q_min;
    truth.joint_max[i] = links[i].q_max;
    truth.joint_speed_max[i] = links[i].speed_max;
  }
  const Eigen::Isometry3d& base = model.base_in_tissue;
  const auto frames = model.kinematics.link_frames(q);
  truth.tip_mm = arms.tip_mm(arm);
  truth.port_mm = base.translation();
  truth.shaft_a_mm = base * frames[3].translation();
  truth.shaft_b_mm = base * frames[4].translation();
  truth.fault = arms.arm(arm).operating_state() == robot::OperatingState::fault;
  truth.fault_reason = arms.fault_reason(arm);
  if (const std::optional<robot::LinkHealth> link = arms.link_health(arm)) {
    truth.remote = true;
    truth.reading_age_s = link->reading_age_s;
    truth.state = link->state;
    truth.homed = link->homed;
    truth.tracking_mm = link->tracking_mm;
    truth.invalid = link->invalid;
  }
  return truth;
}

safety::MonitorSetup monitor_setup(const Config& config, const World& world, const Environment& environment) {
  safety::MonitorSetup setup;
  setup.safety = config.safety;
  // The loop's own guard lets a lateral move run up to force.move_guard_fraction · ε above the
  // larger of ε and its starting force (Scenario B starts it at the limit): the hazard lies above
  // that, at safety.force_limit_factor · ε, so that the paper's strategy is not stopped while a
  // force reading that lies (bias, latency) still is.
  setup.force_limit_n = config.force.limit_n * config.safety.force_limit_factor;
  setup.tick_s = config.motion.tick_s;
  const sim::TissueSimulation& tissue = world.tissue();
  setup.rest_mm = tissue.rest_positions_mm();
  setup.tets = tissue.mesh().tets;
  for (const AttachmentPatch& p : environment.attachments)
    setup.attachments.push_back({p.centre_mm, p.radius_mm});
  const TissueObservation observation = world.observe();
  setup.workspace = {observation.x_min_mm,
                     observation.x_max_mm,
                     observation.y_min_mm,
                     observation.y_max_mm,
                     config.safety.workspace_margin_mm,
                     config.safety.workspace_floor_mm,
                     config.safety.workspace_ceiling_mm};
  setup.first_grasp_exempt = config.reasoner.ignore_aps_first_grasp;
  setup.link_stale_s = config.robot.stale_s;
  setup.tracking_mm = config.robot.tracking_mm;
  return setup;
}

safety::TickInputs tick_truth(const World& world, double t_s, bool solver_failed,
                              const std::string& solver_reason, TruthBuffers& buffers) {
  safety::TickInputs in;
  in.t_s = t_s;
  const sim::TissueSimulation& tissue = world.tissue();
  const sim::TickResult& tick = tissue.last_result();
  const std::vector<Vec3>& rest = tissue.rest_positions_mm();
  for (Arm arm : kArms) {
    const auto a = static_cast<std::size_t>(arm_index(arm));
    in.tool_force_n[a] = tick.tool_force_n[a];
    in.arms[a] = arm_truth(world.arms(), arm);
    std::vector<Vec3>& grasped = buffers.grasped_rest_mm[a];
    grasped.clear();
    for (int node : tissue.grasped_nodes(arm)) grasped.push_back(rest[static_cast<std::size_t>(node)]);
    in.grasped_rest_mm[a] = grasped;
    in.grasped_nodes[a] = tissue.grasped_nodes(arm);
  }
  if (!solver_failed) {
    const int n = tissue.mesh().node_count();
    buffers.positions_mm.resize(static_cast<std::size_t>(n));
    for (int v = 0; v < n; ++v) buffers.positions_mm[static_cast<std::size_t>(v)] = tissue.position_mm(v);
    in.positions_mm = buffers.positions_mm;
  }
  in.solver_failed = solver_failed;
  in.solver_reason = solver_reason;
  return in;
}

}  // namespace fras::framework
