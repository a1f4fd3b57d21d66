#pragma once
/// Every setting of fras, grouped as in configs/robust.yaml. Defaults are fras's own strategy: the
/// paper's values where it states one (docs/architecture.md, "Modelling choices"), fras's choices elsewhere;
/// configs/paper.yaml is the paper-reproduction profile. Units are in the names. Loaded and
/// validated by load_config().

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace fras {

enum class MaterialModel { stvk, neo_hookean, corotated };
enum class ForceMeasure { tool, max_node, ap_reaction };
/// How an attachment point (AP) disc holds the tissue (attachments.model).
enum class AttachmentModel { bottom, through, spring };
/// How a closed gripper holds the captured nodes (grasp.model).
enum class GraspModel { rigid, spring };
/// Which tissue points P_close is drawn from (Alg. 1 line 3): the top-surface point cloud P_t,
/// as the paper writes it, or every FE node (the bottom nodes lying on the ROI included).
enum class ClosePoints { top, all };
enum class Objective { clearance, paper };
/// How the reasoner chooses a grasp: by the rules alone (the paper's), or with the look-ahead's
/// predicted outcome of its best candidates as facts (predictive; asp/predictive.lp).
enum class Strategy { paper, predictive };
/// How the predictive strategy chooses among its predictions (asp/predictive.lp): least_force, the
/// least force among those predicted to expose the ROI, else the paper's rules; most_visible, the
/// most of the ROI uncovered under ε (then the least force), also where none exposes it, and the
/// grasp is kept once nothing admissible is predicted to uncover more.
enum class PredictionChoice { least_force, most_visible };
/// Where move(A, B) carries the grasped tissue in x–y (Alg. 1 compute_target gives (x_B, y_B, z_i)):
/// the current position of B's material point, or p_ROI itself (B is the block above the ROI).
enum class MoveTarget { block_point, roi };

struct TissueConfig {
  std::array<double, 3> size_mm{100.0, 120.0, 5.0};  ///< x × y × z extent of the box mesh
  double element_mm = 5.0;                           ///< in-plane element size of the box mesh
  int layers = 2;                                    ///< element layers through the thickness
  std::string mesh;                                  ///< patient-specific mesh file; "" = box
  /// Meshes with more nodes are refused (exit 2) instead of running for minutes or hours per
  /// tick (BENCHMARKS.md, "inputs that hang": what element sizes give how many nodes).
  int max_nodes = 50000;
  MaterialModel material = MaterialModel::stvk;
  double young_modulus_kpa = 3.0;
  double poisson_ratio = 0.45;
  double density_kg_m3 = 1000.0;
  double gravity_m_s2 = 9.81;  ///< along −z
  bool support = true;         ///< rigid plane z = 0 under the tissue
};

struct AttachmentConfig {
  double fraction = 0.3;         ///< f: share of the N×N blocks that hold an AP disc
  double patch_radius_mm = 5.0;  ///< AP disc radius; at most half a block (input error beyond)
  /// bottom: the bottom-surface nodes inside a disc are fixed; through: every node inside the disc
  /// (x–y), through the thickness, is fixed; spring: the bottom-surface nodes inside a disc are held
  /// at their rest positions by zero-length springs (spring_stiffness_n_m).
  AttachmentModel model = AttachmentModel::bottom;
  /// spring: the stiffness of one whole AP disc, N/m, shared equally by its nodes, so that an AP
  /// holds the same way on every mesh resolution (a per-node stiffness would make a disc stiffer
  /// the finer the mesh).
  double spring_stiffness_n_m = 1000.0;
};

struct RoiConfig {
  double margin_mm = 15.0;  ///< ROI at least this far inside the tissue edges
  /// ROI at least this far from the edge of every AP disc. The default, the P_close radius of
  /// Alg. 1, keeps attached (never moving) tissue out of the points whose displacement measures
  /// visibility; 0 is the literal "outside every AP disc" (see EXPERIMENTS.md for both).
  double attachment_clearance_mm = 10.0;
};

struct AwarenessConfig {
  int grid = 7;                                      ///< N of the N×N grasp-candidate grid
  double visibility_threshold = 0.7;                 ///< δ of Alg. 2
  double close_radius_mm = 10.0;                     ///< P_close radius (Alg. 1) and "far enough" (Alg. 2)
  ClosePoints close_points = ClosePoints::top;       ///< P_close ⊂ P_t (top surface) or all nodes
  double jaw_closed_deg = 20.0;                      ///< jaw angle below which the gripper is closed
  double at_radius_mm = 5.0;                         ///< at(A,B): tool tip within this of the block point
  MoveTarget move_target = MoveTarget::block_point;  ///< x–y target of the lateral move
};

struct ForceConfig {
  double limit_n = 0.5;  ///< ε; 0 disables the force limit
  /// tool force, the paper's max nodal force, or the AP reaction (the largest |Σ reaction| of one
  /// AP disc)
  ForceMeasure measure = ForceMeasure::tool;
  /// Also stop a lateral move that loads the tissue beyond its start (fras's guard; the paper
  /// checks the force during pull only, Alg. 1 line 7).
  bool guard_move = true;
  /// The lateral-move guard's allowance, a fraction of ε: the move stops when the force rises
  /// move_guard_fraction · ε above the larger of ε and the force at the move's start. Scenario B
  /// plans the move at the limit, so it may not start below ε; the allowance lets it drag the
  /// lifted tissue toward the ROI while stopping a move that loads the APs clearly more than the
  /// pull did (docs/architecture.md, "Modelling choices").
  double move_guard_fraction = 0.1;
};

struct GraspConfig {
  double capture_radius_mm = 5.0;  ///< nodes within this of the tool tip follow the tool
  /// rigid: the captured nodes follow the tool tip exactly; spring: each is pulled toward its grasped
  /// offset from the tip by a zero-length spring (spring_stiffness_n_m), and the tool force is the
  /// springs' sum.
  GraspModel model = GraspModel::rigid;
  /// spring: the stiffness of the whole grasp, N/m, shared equally by the captured nodes (the jaw's
  /// stiffness, the same however many nodes the mesh puts between the jaws).
  double spring_stiffness_n_m = 1000.0;
};

struct MotionConfig {
  double pull_height_mm = 50.0;  ///< h of §III-B.3
  double speed_mm_s = 10.0;
  double accel_mm_s2 = 50.0;
  double safe_height_mm = 10.0;  ///< reach travels this far above the tissue
  double tick_s = 0.05;          ///< control tick
  double jaw_time_s = 0.5;       ///< duration of a jaw close or open
  /// Stop a pull or lateral move as soon as the ROI counts as visible, instead of pulling on to
  /// h until the force limit (the paper's pull). Less load, visibility just above δ.
  bool stop_at_exposure = false;
};

struct ReasonerConfig {
  Objective objective = Objective::clearance;
  /// "Far enough" from the APs: clearance counts up to this (≈ one block pitch at N = 7; measured
  /// against 30 mm in EXPERIMENTS.md: 30 mm pushes the grasp far from the ROI at f = 0.3).
  double clearance_cap_mm = 15.0;
  double deadline_ms = 1000.0;
  int max_replans = 5;
  bool ignore_aps_first_grasp = false;  ///< Scenario C
  int max_horizon = 12;                 ///< steps the incremental solve may grow to
  /// Build the clingo Control of the next plan in the background after each plan, while the arms
  /// move (fresh re-plan mode, fras's encoding): a re-plan then starts from the loaded knowledge base
  /// with check(0) and the first 4 steps ground (asp/prepared.lp) and grounds only base.
  bool prepare_ahead = true;
  Strategy strategy = Strategy::paper;
  /// predictive: the ASP objective's k best grasp points whose outcome the look-ahead simulates.
  int lookahead_k = 8;
  /// predictive: when none of the k best is predicted to expose the ROI, predict the next k of the
  /// objective, until one is or every admissible grasp point has been predicted.
  bool lookahead_widen = false;
  PredictionChoice prediction_choice = PredictionChoice::least_force;
  /// predictive: the look-ahead mesh's element size, mm (0 = the episode's own tissue.element_mm).
  double lookahead_element_mm = 0.0;
  /// predictive: the look-ahead's control tick, s (0 = motion.tick_s); quasi-static, so a longer
  /// tick only takes larger load increments.
  double lookahead_tick_s = 0.0;
};

struct SolverConfig {
  double tolerance = 1.0e-6;  ///< free-node force residual relative to the tissue weight
  int max_newton_iterations = 30;
  int max_halvings = 6;  ///< tool increment halvings before a tick fails
  bool dynamic = false;  ///< implicit Euler instead of quasi-static
  double dt_s = 0.05;    ///< time step of the dynamic solve
  int threads = 0;       ///< assembly threads; 0 = all cores
  /// One tick's budget: Newton iterations summed over its increments, halvings and dynamic
  /// relaxation. Past it the tick fails ("no equilibrium within the budget"), which the safety
  /// monitor turns into a safe stop, instead of searching on for minutes. Checked between Newton
  /// solves (a tick overruns it by at most max_newton_iterations); deterministic, unlike the
  /// wall-time budget below. The default is far above what a solvable tick uses (BENCHMARKS.md).
  int tick_budget_newton_iterations = 3000;
  /// The same as wall time, s: the last resort where an iteration itself grows slow (a huge mesh);
  /// it depends on the machine's speed and load, so the iteration budget is meant to bind first.
  double tick_budget_s = 60.0;
};

/// The independent safety monitor (src/safety; README "Safety"): thresholds of its hazard table.
struct SafetyConfig {
  /// true: a hazard starts a safe stop; false: shadow mode, hazards are only counted (as
  /// safety_violations), to measure what the faults would do without the monitor.
  bool react = true;
  /// The force hazard's limit as a multiple of ε (force.limit_n): the true tool force above
  /// force_limit_factor · ε is a hazard. Above 1 + force.move_guard_fraction so that the loop's own
  /// lateral-move allowance (a move started at ε may reach 1.1 ε at the defaults) is not a safe
  /// stop, while a force reading that lies (bias, latency) still is (docs/architecture.md,
  /// "Modelling choices").
  double force_limit_factor = 1.2;
  /// Ticks the true tool force may stay above force_limit_factor · ε before it is a hazard.
  int force_ticks = 1;
  /// A force or kinematics reading older than this is stale (4 control ticks at the default).
  double stale_s = 0.2;
  /// Tissue tear threshold: largest engineering strain of any mesh edge off the jaws; 0 disables
  /// the check. The ultimate local strain of human liver capsule in uniaxial tensile tests to
  /// failure is 47 ± 29 % (Brunon, Bruyère-Garnier, Coret, J. Biomech. 43(11):2221, 2010), but the
  /// paper's coarse mesh with pinned attachment points reaches 48–89 % in every nominal episode
  /// (EXPERIMENTS.md, safety), so the check is off by default until the tissue model is
  /// calibrated for strain; set 0.47 to apply the literature value.
  double tear_strain = 0.0;
  /// Cartesian tool-tip speed limit, mm/s (our choice: 5× the default motion.speed_mm_s; the
  /// PSM's joint speed limits are those of robot/psm_kinematics.hpp).
  double tip_speed_max_mm_s = 50.0;
  /// The tool shaft may pass at most this far from the port (the RCM), mm.
  double rcm_tolerance_mm = 1.0;
  /// Workspace: the tool tip within the tissue's rest x–y extent grown by this margin, mm...
  double workspace_margin_mm = 30.0;
  /// ...no more than this below the support plane z = 0 (into the underlying anatomy), mm...
  double workspace_floor_mm = 1.0;
  /// ...and no higher than this above it, mm.
  double workspace_ceiling_mm = 150.0;
};

/// Fault injection (src/safety/fault_injector.hpp). Every fault is off at its default; each draw
/// comes from a generator seeded by the episode's seed, so a faulted episode is still a function
/// of its seed.
struct FaultConfig {
  double force_noise_n = 0.0;   ///< σ of Gaussian noise on each force reading, N
  double force_bias_n = 0.0;    ///< constant offset added to each force reading, N
  double force_dropout = 0.0;   ///< probability that a tick brings no new force sample
  int force_latency_ticks = 0;  ///< the force reading is this many ticks old
  /// Probability that a tick's force sample is invalid (NaN), as a sensor driver reports a
  /// corrupt or saturated frame.
  double force_invalid = 0.0;
  double kinematics_noise_mm = 0.0;  ///< σ of Gaussian noise on each tool-tip coordinate, mm
  int kinematics_latency_ticks = 0;  ///< the tool-tip reading is this many ticks old
  /// Grasp slip: the tissue slips out of the jaws when the true tool force passes this pinch
  /// limit, N (the paper does not model slippage); 0 = never.
  double grasp_slip_n = 0.0;
  double deadline_miss = 0.0;      ///< probability that a reasoner call misses its deadline
  double fe_nonconvergence = 0.0;  ///< probability per tick that the FE solve fails
  double arm_fault = 0.0;          ///< probability per tick that a PSM goes to CRTK FAULT
  // The robot link (robot.backend ros only; the in-process arms have no link):
  double link_drop = 0.0;     ///< probability that a reading (measured_cp, jaw/measured_js) is lost
  double link_delay_s = 0.0;  ///< every reading arrives this late, s
  double link_freeze =
      0.0;  ///< probability per tick that an arm's readings freeze (keep coming, stop changing)
};

/// Where the arms are: fras's own simulated PSMs in process, or arms behind ROS 1 (src/ros).
enum class RobotBackend { simulated, ros };

/// One arm's link and registration (robot.arms.psm1 / robot.arms.psm2). CRTK reports an arm's
/// poses in its base frame (the RCM frame of a PSM, metres); fras works in the tissue frame (mm).
struct ArmLinkConfig {
  std::string ros_namespace;  ///< the dVRK 2.x arm namespace, e.g. /PSM1 (ros backend)
  /// The arm's base frame in the tissue frame: origin, mm...
  std::array<double, 3> base_translation_mm{};
  /// ...and rotation as roll, pitch, yaw about the tissue's x, y, z axes (R = Rz(y)·Ry(p)·Rx(r)), degrees.
  std::array<double, 3> base_rotation_rpy_deg{};
};

/// The robot link (robot.*). The default registration is the simulated PSMs' placement (robot/psm_setup.hpp):
/// PSM1's RCM at (0, 40, 140) mm, PSM2's at (0, −40, 140) mm, both aligned with the tissue frame.
struct RobotConfig {
  RobotBackend backend = RobotBackend::simulated;
  std::array<ArmLinkConfig, 2> arms{
      {{"/PSM1", {0.0, 40.0, 140.0}, {0.0, 0.0, 0.0}}, {"/PSM2", {0.0, -40.0, 140.0}, {0.0, 0.0, 0.0}}}};
  double connect_timeout_s = 3.0;  ///< the ROS master must answer within this
  double ready_timeout_s = 10.0;   ///< each arm ENABLED, homed and at its start pose within this
  double reading_timeout_s = 0.5;  ///< per tick, the wait for the arm's reading of the tick's command
  double stale_s = 0.1;            ///< a measured_cp older than this is a hazard (link_stale)
  double tracking_mm = 5.0;        ///< measured tip this far from the commanded tip is a hazard
};

struct Config {
  std::uint64_t seed = 1;
  TissueConfig tissue;
  AttachmentConfig attachments;
  RoiConfig roi;
  AwarenessConfig awareness;
  ForceConfig force;
  GraspConfig grasp;
  MotionConfig motion;
  ReasonerConfig reasoner;
  SolverConfig solver;
  SafetyConfig safety;
  FaultConfig faults;
  RobotConfig robot;
};

/// Loads a YAML config, applies `key=value` overrides (dotted keys), validates everything.
/// An empty path means the built-in defaults (equal to configs/robust.yaml).
/// @throws InputError one line naming the file, the dotted key and the allowed range.
/// `overrides_name` is how errors name the overrides' origin ("--set" on the command line,
/// "overrides" in Python).
Config load_config(const std::filesystem::path& path, const std::vector<std::string>& overrides = {},
                   const std::string& overrides_name = "--set");

/// The effective config as YAML, loadable by load_config.
std::string dump_config(const Config& config);

/// Names used in YAML for the enums.
const char* to_string(MaterialModel model);
const char* to_string(ForceMeasure measure);
const char* to_string(ClosePoints points);
const char* to_string(Objective objective);
const char* to_string(Strategy strategy);
const char* to_string(PredictionChoice choice);
const char* to_string(AttachmentModel model);
const char* to_string(GraspModel model);
const char* to_string(MoveTarget target);
const char* to_string(RobotBackend backend);

}  // namespace fras
