# fras's own strategy (the built-in defaults): the paper's stated values (§IV: tissue, E, ν, N, ε,
# δ, h) with the choices that make retraction succeed (EXPERIMENTS.md, "Two profiles"): the ROI
# placed clear of the APs, the clearance objective, StVK. configs/paper.yaml is the paper's strategy.
seed: 1
tissue:
  size_mm: [100, 120, 5]     # x × y × z (§IV)
  element_mm: 5              # in-plane element size of the structured box mesh
  layers: 2                  # element layers through the thickness
  mesh: ""                   # patient-specific tetrahedral mesh (.msh, .vtk, .vtu); "" = box
  max_nodes: 50000           # larger meshes are refused (element_mm 1 gives 36 663 nodes)
  material: stvk             # stvk | neo_hookean | corotated (§IV: St Venant–Kirchhoff)
  young_modulus_kpa: 3.0     # §IV
  poisson_ratio: 0.45        # §IV
  density_kg_m3: 1000
  gravity_m_s2: 9.81         # along −z
  support: true              # rigid plane z = 0 under the tissue
attachments:
  fraction: 0.3              # f: share of the N×N blocks holding an AP disc (§IV-B)
  patch_radius_mm: 5         # AP disc radius, at most half a block
  model: bottom              # bottom (bottom nodes in a disc fixed) | through (all nodes in it fixed) | spring
  spring_stiffness_n_m: 1000 # spring: one AP disc's stiffness, N/m, shared equally by its nodes
roi:
  margin_mm: 15              # ROI at least this far inside the tissue edges
  attachment_clearance_mm: 10 # ...and this far from every AP disc edge (0 = just outside)
awareness:
  grid: 7                    # N (§IV-A)
  visibility_threshold: 0.7  # δ (§IV)
  close_radius_mm: 10        # P_close radius and "far enough" distance (Alg. 1–2)
  close_points: top          # P_close from P_t, the top-surface point cloud (Alg. 1) | all FE nodes
  jaw_closed_deg: 20         # Alg. 2
  at_radius_mm: 5            # Alg. 2
force:
  limit_n: 0.5               # ε (§IV-A); 0 = no limit
  measure: tool              # tool | max_node (the paper's literal max over nodes) | ap_reaction (most loaded AP disc)
  guard_move: true           # also guard the lateral move (fras's guard; the paper checks the force during pull only)
  move_guard_fraction: 0.1   # the move stops when the force rises this · ε above max(ε, its start force)
grasp:
  capture_radius_mm: 5       # §III-B.4
  model: rigid               # rigid (captured nodes follow the tip) | spring (pulled to it by springs)
  spring_stiffness_n_m: 1000 # spring: the whole grasp's stiffness, N/m, shared equally by its nodes
motion:
  pull_height_mm: 50         # h (§III-B.3)
  speed_mm_s: 10
  accel_mm_s2: 50
  safe_height_mm: 10
  tick_s: 0.05
  jaw_time_s: 0.5
  stop_at_exposure: false    # true: stop pulling once the ROI is visible (paper: pull on to h)
reasoner:
  objective: clearance       # clearance | paper
  clearance_cap_mm: 15       # "far enough" from the APs (≈ one block at N = 7; see EXPERIMENTS.md)
  deadline_ms: 1000
  max_replans: 5
  ignore_aps_first_grasp: false   # Scenario C
  max_horizon: 12
  prepare_ahead: true        # build the next plan's clingo Control (knowledge base loaded, steps ground) in the background after each plan
  strategy: paper            # paper (the rules alone) | predictive (the look-ahead's predictions as facts, asp/predictive.lp)
  lookahead_k: 8             # predictive: the objective's k best grasp points simulated before the grasp
  lookahead_widen: false     # predictive: none of the k best predicted to expose the ROI: predict the next k, until one is or all are predicted
  prediction_choice: least_force  # predictive: least_force (among those predicted to expose, else the paper's rules) or most_visible (the most uncovered under ε, also where none exposes, kept once nothing is predicted to uncover more)
  lookahead_element_mm: 0    # predictive: the look-ahead mesh's element size, mm (0 = tissue.element_mm)
  lookahead_tick_s: 0        # predictive: the look-ahead's control tick, s (0 = motion.tick_s)
solver:
  tolerance: 1.0e-6          # free-node residual relative to the tissue weight
  max_newton_iterations: 30
  max_halvings: 6
  dynamic: false
  dt_s: 0.05
  threads: 0                 # 0 = all cores
  tick_budget_newton_iterations: 3000  # a tick past this many Newton iterations fails (no equilibrium within the budget): a safe stop, never a hang
  tick_budget_s: 60          # ... or past this wall time, s (depends on the machine; the iteration budget binds first)
safety:                      # the independent safety monitor (README, Safety)
  react: true                # false: shadow mode, hazards only counted (safety_violations); a failed FE solve stops either way
  force_limit_factor: 1.2    # the force hazard: true tool force above this · ε (above 1 + force.move_guard_fraction, the loop's own allowance)
  force_ticks: 1             # ticks the true tool force may stay above force_limit_factor · ε before it is a hazard
  stale_s: 0.2               # a force or kinematics reading older than this is stale
  tear_strain: 0            # largest edge strain off the jaws; 0 = off (liver capsule fails at 0.47 ± 0.29, Brunon et al. 2010; the paper's mesh reaches 0.48–0.89 nominally)
  tip_speed_max_mm_s: 50     # Cartesian tool-tip speed limit (our choice, 5× motion.speed_mm_s)
  rcm_tolerance_mm: 1        # the shaft passes at most this far from the port
  workspace_margin_mm: 30    # tool tip within the tissue's x–y extent grown by this...
  workspace_floor_mm: 1      # ...at most this below the support plane...
  workspace_ceiling_mm: 150  # ...and at most this above it
faults:                      # fault injection, all off (README, Safety; fras campaign --faults)
  force_noise_n: 0           # σ of the force reading's noise, N
  force_bias_n: 0            # offset of the force reading, N
  force_dropout: 0           # probability per tick of no new force sample
  force_latency_ticks: 0     # age of the force reading, ticks
  force_invalid: 0           # probability per tick of an invalid (NaN) force sample
  kinematics_noise_mm: 0     # σ of each tool-tip coordinate's noise, mm
  kinematics_latency_ticks: 0  # age of the tool-tip reading, ticks
  grasp_slip_n: 0            # pinch limit: the tissue slips out above this true tool force, N; 0 = never
  deadline_miss: 0           # probability per reasoner call of a missed deadline
  fe_nonconvergence: 0       # probability per tick of an FE solve failure
  arm_fault: 0               # probability per tick of a PSM going to CRTK FAULT
