speeds:
  search_min: 0.1
  search_max: 8.0
model:
  urdf_package: example-robot-data
  urdf_path: a1_description/urdf/a1.urdf
  trunk:
    mass: 4.713
    com:
    - 0.012731
    - 0.002186
    - 0.000515
    inertia:
    - 0.01683993
    - 8.3902e-05
    - 0.000597679
    - 0.056579028
    - 2.5134e-05
    - 0.064713601
  imu_mass: 0.001
  imu_inertia: 0.0001
  hip_x: 0.183
  hip_y: 0.047
  thigh_offset_y: 0.08505
  torque_limit:
    hip: 20.0
    thigh: 55.0
    calf: 55.0
  speed_limit:
    hip: 52.4
    thigh: 28.6
    calf: 28.6
  armature:
    hip: 0.0
    thigh: 0.0
    calf: 0.0
  foot_frames:
    FR: FR_foot
    FL: FL_foot
    RR: RR_foot
    RL: RL_foot
  foot_radius: 0.02
  gravity: 9.81
bounds:
  base_y: 0.1
  base_z:
  - 0.12
  - 0.45
  base_angle_deg: 50.0
  hip_deg:
  - -20.0
  - 20.0
  thigh_deg:
  - -60.0
  - 120.0
  calf_deg:
  - -120.0
  - -52.5
  base_speed: 15.0
  acceleration: 30000.0
  domain_duration:
  - 0.03
  - 1.0
  friction: 0.6
  clearance_stance: 0.02
  clearance_flight: 0.04
  touchdown_velocity_xy:
  - -1.0
  - 1.0
  touchdown_velocity_z:
  - -1.0
  - 0.0
  speed_tolerance: 0.01
  lag_margin: 0.02
grid:
  intervals_single: 10
  intervals_other: 5
objective:
  torque_regularisation: 0.001
  power_points: 8
  power_abs: smooth
  power_smoothing: 0.01
guess:
  stride_periods:
  - 0.3
  - 0.36
  - 0.42
  base_height: 0.28
  swing_height: 0.06
  single_fraction: 0.16
  coarse_grid:
    intervals_single: 3
    intervals_other: 2
  coarse_power_abs: slack
  mirror_twin: true
solver:
  tol: 0.0001
  constr_viol_tol: 1.0e-07
  max_iter: 3000
  max_iter_warm: 1000
  max_iter_coarse: 600
  warm_retry_line_search: true
  warm_halvings: 2
  warm_torque_restart: true
  warm_retry_restoration: false
  warm_gap_max: 0.35
  warm_bound_push: 1.0e-06
  refine_bound_push: 1.0e-06
  max_iter_regrid: 8000
  linear_solver: mumps
  objective_scale: 100.0
  mu_strategy: adaptive
  line_search_cold: filter
  line_search_warm: filter
  print_level: 0
  compile: true
  cache_dir: .gallop-cache
verify:
  dynamics_residual: 0.001
  foot_height: 0.001
  foot_slip: 0.001
  foot_speed: 0.01
  consistency: 1.0e-06
  impact: 0.0001
  force: 0.0001
  limits: 0.0001
  periodicity: 1.0e-05
  cot_agreement: 0.02
  cot_interpolated: 0.03
  momentum: 0.01
  solver_box: 0.99
