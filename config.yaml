# gallop: the study's configuration. Every number of the study lives here.
# Units: SI (m, s, kg, N, N m, rad/s); angles in degrees where the key says _deg.
# Validated against workflow/schemas/config.schema.yaml; unknown keys are errors.

results_dir: results       # the workflow's outputs: the study's, committed
gaits: [TG0, RG0, TGG, RGG, TGE, RGE, TG2, RG2]

speeds:
  start: 0.5        # m/s, slowest speed of the sweep
  stop: 6.6         # m/s, fastest speed of the sweep
  step: 0.1         # m/s
  seed: 2.0         # m/s, solved cold; every other speed continues from its neighbour
  search_min: 0.1   # m/s, smallest speed `gallop solve` accepts
  search_max: 8.0   # m/s, largest speed `gallop solve` accepts

model:
  urdf_package: example-robot-data
  urdf_path: a1_description/urdf/a1.urdf
  trunk:
    mass: 4.713
    com: [0.012731, 0.002186, 0.000515]
    # inertia about the COM in the trunk frame: Ixx, Ixy, Ixz, Iyy, Iyz, Izz (kg m^2)
    inertia: [0.01683993, 8.3902e-05, 0.000597679, 0.056579028, 2.5134e-05, 0.064713601]
  imu_mass: 0.001            # kg, the URDF's imu_link at the trunk origin
  imu_inertia: 1.0e-4        # kg m^2, the imu_link's about each of its axes (URDF)
  hip_x: 0.183               # m, |x| of the hip joints in the trunk frame
  hip_y: 0.047               # m, |y| of the hip joints in the trunk frame
  thigh_offset_y: 0.08505    # m, |y| of the thigh joint from the hip joint
  torque_limit: {hip: 20.0, thigh: 55.0, calf: 55.0}          # N m
  speed_limit: {hip: 52.4, thigh: 28.6, calf: 28.6}           # rad/s
  armature: {hip: 0.0, thigh: 0.0, calf: 0.0}   # kg m^2, reflected rotor inertia per joint (SPEC 1: rigid)
  foot_frames: {FR: FR_foot, FL: FL_foot, RR: RR_foot, RL: RL_foot}
  foot_radius: 0.02          # m, the stance foot point is this high above the ground
  gravity: 9.81              # m/s^2

bounds:
  base_y: 0.1                # m, |y| of the base
  base_z: [0.12, 0.45]       # m
  base_angle_deg: 50.0       # |yaw|, |pitch|, |roll|
  hip_deg: [-20.0, 20.0]
  thigh_deg: [-60.0, 120.0]
  calf_deg: [-120.0, -52.5]
  base_speed: 15.0           # m/s and rad/s, |rates| of the base coordinates
  acceleration: 30000.0      # m/s^2 and rad/s^2, |a| of every coordinate: a box for the solver, not a
                             # robot limit (SPEC 3 has none); 600 and 1e4 bound optima (measurements)
  domain_duration: [0.03, 1.0]   # s
  friction: 0.6              # Coulomb coefficient; the pyramid uses friction / sqrt(2)
  clearance_stance: 0.02     # m, swing foot above the ground at mid-domain in stance domains
  clearance_flight: 0.04     # m, the same in flight domains
  touchdown_velocity_xy: [-1.0, 1.0]   # m/s, landing foot velocity just before touchdown
  touchdown_velocity_z: [-1.0, 0.0]    # m/s
  speed_tolerance: 0.01      # m/s, |average forward speed - target|
  lag_margin: 0.02           # stride fractions: each pair's touchdown lag <= 0.5 - this

grid:
  intervals_single: 10       # Hermite-Simpson intervals in single-stance domains
  intervals_other: 5         # ... in double-stance and flight domains

objective:
  torque_regularisation: 1.0e-3   # weight of the normalised squared-torque integral added to the CoT
  power_points: 8                 # |u qdot| on 8 + 1 equally spaced points per interval (even; gallop/quadrature.py)
  power_abs: smooth               # |p| by exact slacks (slack) or by sqrt(p^2 + power_smoothing) (smooth)
  power_smoothing: 1.0e-2         # W^2, the smooth form's eps: |p| + at most 0.1 W per joint and sample

guess:
  stride_periods: [0.30, 0.36, 0.42]   # s, a cold solve from each; the best verified one is kept
  base_height: 0.28          # m
  swing_height: 0.06         # m, peak lift of a swing foot above its stance height
  single_fraction: 0.16      # share of the stride per single-stance domain (the rest split evenly)
  coarse_grid: {intervals_single: 3, intervals_other: 2}   # cold solves start here, then refine
  coarse_power_abs: slack    # objective.power_abs on the coarse grid
  mirror_twin: true          # also from the twin gait's (FR- <-> FL-first) cold solve, mirrored: twice the time

solver:
  tol: 1.0e-4               # Ipopt's scaled KKT error (objective scaled by objective_scale)
  constr_viol_tol: 1.0e-7    # largest constraint residual (rad, m, m/s, N, N m), below verify's tolerances
  max_iter: 3000             # Ipopt iterations of a cold solve's stage
  max_iter_warm: 1000        # ... of one warm step
  max_iter_coarse: 600       # CoT stage on guess.coarse_grid, only a start for the fine grid
  # the ladder of a failed warm step (or one verify rejects), in this order:
  warm_retry_line_search: true   # once more with the other line search (filter <-> cg-penalty)
  warm_halvings: 2           # then as two half steps of speed, a failed half as two quarters
  warm_torque_restart: true  # then the squared-torque stage at the target speed from the neighbour, then CoT
  warm_retry_restoration: false  # then once from Ipopt's restoration phase (never converged when tried)
  warm_gap_max: 0.35         # m/s: a step farther than this from the nearest converged speed is not solved
  warm_bound_push: 1.0e-6    # Ipopt warm_start_*_bound_push of a warm step (1e-8 took twice the iterations)
  refine_bound_push: 1.0e-6  # Ipopt bound_push, bound_frac (and slack_) from another grid's optimum
  max_iter_regrid: 8000      # Ipopt iterations from a solution resampled onto another grid (mesh check)
  linear_solver: mumps       # Ipopt's linear solver (the only one on PyPI that worked here)
  objective_scale: 100.0     # Ipopt obj_scaling_factor
  mu_strategy: adaptive      # Ipopt barrier update (adaptive: fewer iterations here)
  line_search_cold: filter   # Ipopt line_search_method from a guess
  line_search_warm: filter   # ... from a neighbour's solution
  print_level: 0             # Ipopt's output (0: none; the solve logs its stages)
  compile: true              # compile the NLP's functions with gcc (cached on disk; false: slower, same numbers)
  cache_dir: .gallop-cache   # where, relative to the repository

verify:
  dynamics_residual: 1.0e-3  # N, N m at every stored node
  foot_height: 1.0e-3        # m, stance foot height drift (5% of the foot radius)
  foot_slip: 1.0e-3          # m, stance foot drift from its touchdown point
  foot_speed: 1.0e-2         # m/s, stance foot speed at every node
  consistency: 1.0e-6        # collocation defect (rad, m, rad/s, m/s)
  impact: 1.0e-4             # m/s, post-impact velocity against the impact map
  force: 1.0e-4              # N, unilateral and friction violation
  limits: 1.0e-4             # relative violation of torque, speed and joint limits
  periodicity: 1.0e-5        # rad, m, m/s: coordinates and rates across the stride's closing event
  cot_agreement: 0.02        # relative, quadrature vs stored CoT
  cot_interpolated: 0.03     # relative, CoT of the interpolated trajectory (64 samples per interval) vs stored
  momentum: 1.0e-2           # relative to m g T: centroidal momentum change over a domain vs the impulse
                             # of gravity and contact forces (sees dynamics that fail between nodes)
  solver_box: 0.99           # largest fraction of bounds.acceleration and base_speed a solution may reach

polish:                      # after a gait's chains (gallop/polish.py, gallop/mesh.py)
  basin_threshold: 0.02      # re-solve a point whose CoT is this far (relative) above its neighbours' line
  rounds: 5                  # at most this many rounds of such re-solves
  retry_chain_ends: true     # a cold solve at a chain's first failed speed where no new limit binds there
  mesh_low_speed: 1.0        # m/s, the mesh check's low speed (besides each gait's highest)

validation:
  torso_speed: 5.0           # m/s, speed of the torso-motion figure
  diagram_speed: 2.0         # m/s, speed of the gait diagrams

simulation:                  # MuJoCo validation (gallop/simulate.py)
  speeds: [2.0]              # m/s, the optimised gaits simulated (each gait of `gaits`)
  strides: 20                # strides run from the optimised orbit
  timestep: 5.0e-4           # s, MuJoCo step
  control_period: 1.0e-3     # s, one QP per period
  contact_solref: [0.002, 1.0]   # s, -: MuJoCo contact time constant and damping ratio, stiff (default 0.02 s sinks)
  kp: 1600.0                 # 1/s^2, PD feedback on the reference accelerations
  kd: 80.0                   # 1/s
  x_feedback: 0.3            # share of kp on the base's forward position error (its speed is tracked in full)
  foot_placement: 0.1        # s: each landing foot moves by this times the base's horizontal velocity error
  w_base: 10.0               # weight of the base's accelerations against a joint's
  w_contact: 100.0           # weight of the stance feet's acceleration
  w_force: 10.0              # weight of the force tracking, forces in m g units
  w_torque: 1.0              # weight of the torque tracking, torques in torque-limit units
  fall_height: 0.15          # m, base height below which the robot has fallen
  fall_angle_deg: 60.0       # |roll| or |pitch| above which it has fallen
