#pragma once
/// What situation awareness receives each tick (Alg. 1 inputs S_E and S_R).

#include "core/types.hpp"

#include <array>
#include <vector>

namespace fras {

/// State of the environment S_E = {P_t, P_f, p_ROI, Σ}, from the FE simulation (or sensors).
struct TissueObservation {
  std::vector<Vec3> top_points_mm;               ///< P_t: current top-surface node positions
  std::vector<Vec3> rest_top_points_mm;          ///< the same nodes at rest (x–y used for blocks)
  std::vector<Vec3> attachment_points_mm;        ///< P_f: centres of the AP discs (tissue frame)
  double attachment_radius_mm = 5.0;             ///< AP disc radius
  std::vector<Vec3> tissue_points_mm;            ///< all node positions (for P_close and visibility)
  Vec3 roi_mm = Vec3::Zero();                    ///< p_ROI
  std::array<double, 2> tool_force_n{0.0, 0.0};  ///< |sum of reactions over grasped nodes|, per arm
  double max_node_force_n = 0.0;                 ///< max over Dirichlet nodes of |reaction| (paper's max Σ)
  double ap_reaction_n = 0.0;                    ///< max over AP discs of |Σ reactions of its nodes|, N
  std::array<int, 2> grasped_nodes{0, 0};        ///< nodes captured by each arm's grasp
  double x_min_mm = -50.0, x_max_mm = 50.0;      ///< tissue x–y extent at rest (block grid)
  double y_min_mm = -60.0, y_max_mm = 60.0;
};

/// State of the robot S_R = {j_1,2, p_1,2}.
struct RobotState {
  std::array<Vec3, 2> tip_mm{Vec3::Zero(), Vec3::Zero()};  ///< tool tip, tissue frame
  std::array<double, 2> jaw_deg{60.0, 60.0};               ///< jaw opening angle
};

}  // namespace fras
