$schema: "https://json-schema.org/draft/2020-12/schema"
description: gallop study configuration (config.yaml). SI units unless a key says otherwise.
type: object
additionalProperties: false
definitions:
  pos: {type: number, exclusiveMinimum: 0}
  range: {type: array, items: {type: number}, minItems: 2, maxItems: 2}
  leg3:
    type: object
    additionalProperties: false
    required: [hip, thigh, calf]
    properties:
      hip: {$ref: "#/definitions/pos"}
      thigh: {$ref: "#/definitions/pos"}
      calf: {$ref: "#/definitions/pos"}
  leg3_nonneg:
    type: object
    additionalProperties: false
    required: [hip, thigh, calf]
    properties:
      hip: {type: number, minimum: 0}
      thigh: {type: number, minimum: 0}
      calf: {type: number, minimum: 0}
required: [results_dir, gaits, speeds, model, bounds, grid, objective, guess, solver, verify, polish,
           simulation]
properties:
  results_dir:
    description: the workflow's output directory, relative to the working directory
    type: string
    pattern: "^[A-Za-z0-9_.-]+(/[A-Za-z0-9_.-]+)*$"
  gaits:
    description: gait ids to sweep (TG0 RG0 TGG RGG TGE RGE TG2 RG2, optionally with -FL)
    type: array
    minItems: 1
    items: {type: string, pattern: "^[TR]G[0GE2](-FL)?$"}
  speeds:
    type: object
    additionalProperties: false
    required: [start, stop, step, seed, search_min, search_max]
    properties:
      start: {$ref: "#/definitions/pos", description: "slowest sweep speed, m/s"}
      stop: {$ref: "#/definitions/pos", description: "fastest sweep speed, m/s"}
      step: {$ref: "#/definitions/pos", description: "sweep step, m/s"}
      seed: {$ref: "#/definitions/pos", description: "speed solved cold, m/s"}
      search_min: {$ref: "#/definitions/pos", description: "smallest accepted speed, m/s"}
      search_max: {$ref: "#/definitions/pos", description: "largest accepted speed, m/s"}
  model:
    type: object
    additionalProperties: false
    required: [urdf_package, urdf_path, trunk, imu_mass, imu_inertia, hip_x, hip_y, thigh_offset_y,
               torque_limit, speed_limit, foot_frames, foot_radius, gravity]
    properties:
      urdf_package: {type: string, description: "Python distribution that ships the URDF"}
      urdf_path: {type: string, description: "path of the URDF inside that distribution"}
      trunk:
        type: object
        additionalProperties: false
        required: [mass, com, inertia]
        properties:
          mass: {$ref: "#/definitions/pos", description: "kg"}
          com: {type: array, items: {type: number}, minItems: 3, maxItems: 3, description: "m, trunk frame"}
          inertia: {type: array, items: {type: number}, minItems: 6, maxItems: 6,
                    description: "Ixx Ixy Ixz Iyy Iyz Izz about the COM, kg m^2"}
      imu_mass: {type: number, minimum: 0, description: "kg, at the trunk origin"}
      imu_inertia: {type: number, minimum: 0, description: "kg m^2, about each axis of the IMU link (at the trunk origin)"}
      hip_x: {$ref: "#/definitions/pos", description: "m"}
      hip_y: {$ref: "#/definitions/pos", description: "m"}
      thigh_offset_y: {$ref: "#/definitions/pos", description: "m"}
      torque_limit: {$ref: "#/definitions/leg3", description: "N m"}
      speed_limit: {$ref: "#/definitions/leg3", description: "rad/s"}
      armature: {$ref: "#/definitions/leg3_nonneg",
                 description: "kg m^2, reflected rotor inertia per joint (0: rigid, SPEC 1)"}
      foot_frames:
        type: object
        additionalProperties: false
        required: [FR, FL, RR, RL]
        properties:
          FR: {type: string}
          FL: {type: string}
          RR: {type: string}
          RL: {type: string}
      foot_radius: {type: number, minimum: 0, description: "m"}
      gravity: {$ref: "#/definitions/pos", description: "m/s^2"}
  bounds:
    type: object
    additionalProperties: false
    required: [base_y, base_z, base_angle_deg, hip_deg, thigh_deg, calf_deg, base_speed,
               acceleration, domain_duration, friction, clearance_stance, clearance_flight,
               touchdown_velocity_xy, touchdown_velocity_z, speed_tolerance, lag_margin]
    properties:
      base_y: {$ref: "#/definitions/pos", description: "m"}
      base_z: {$ref: "#/definitions/range", description: "m"}
      base_angle_deg: {$ref: "#/definitions/pos", description: "deg, |yaw| |pitch| |roll|"}
      hip_deg: {$ref: "#/definitions/range"}
      thigh_deg: {$ref: "#/definitions/range"}
      calf_deg: {$ref: "#/definitions/range"}
      base_speed: {$ref: "#/definitions/pos", description: "m/s, rad/s"}
      acceleration: {$ref: "#/definitions/pos", description: "m/s^2, rad/s^2"}
      domain_duration: {$ref: "#/definitions/range", description: "s"}
      friction: {$ref: "#/definitions/pos"}
      clearance_stance: {type: number, minimum: 0, description: "m"}
      clearance_flight: {type: number, minimum: 0, description: "m"}
      touchdown_velocity_xy: {$ref: "#/definitions/range", description: "m/s"}
      touchdown_velocity_z: {$ref: "#/definitions/range", description: "m/s"}
      speed_tolerance: {$ref: "#/definitions/pos", description: "m/s"}
      lag_margin: {type: number, minimum: 0, maximum: 0.5, description: "stride fractions: touchdown lag within a pair <= 0.5 - lag_margin"}
  grid:
    type: object
    additionalProperties: false
    required: [intervals_single, intervals_other]
    properties:
      intervals_single: {type: integer, minimum: 1}
      intervals_other: {type: integer, minimum: 1}
  objective:
    type: object
    additionalProperties: false
    required: [torque_regularisation, power_points, power_abs, power_smoothing]
    properties:
      torque_regularisation: {type: number, minimum: 0}
      power_points: {type: integer, minimum: 2, multipleOf: 2,
                     description: "trapezoid points per interval for the CoT (even)"}
      power_abs: {enum: [slack, smooth],
                  description: "|u qdot| by exact slacks or by sqrt(p^2 + power_smoothing)"}
      power_smoothing: {$ref: "#/definitions/pos", description: "W^2, eps of the smooth |p|"}
  guess:
    type: object
    additionalProperties: false
    required: [stride_periods, base_height, swing_height, single_fraction, coarse_power_abs, mirror_twin]
    properties:
      stride_periods: {type: array, minItems: 1, items: {$ref: "#/definitions/pos"}, description: "s"}
      mirror_twin: {type: boolean, description: "cold solves also start from the twin gait's cold solve, mirrored"}
      base_height: {$ref: "#/definitions/pos", description: "m"}
      swing_height: {$ref: "#/definitions/pos", description: "m"}
      single_fraction: {type: number, exclusiveMinimum: 0, exclusiveMaximum: 0.25}
      coarse_grid:
        description: grid of the first cold solve, refined onto `grid` (omit to solve on `grid` directly)
        type: object
        additionalProperties: false
        required: [intervals_single, intervals_other]
        properties:
          intervals_single: {type: integer, minimum: 1}
          intervals_other: {type: integer, minimum: 1}
      coarse_power_abs: {enum: [slack, smooth], description: "objective.power_abs on coarse_grid"}
  solver:
    type: object
    additionalProperties: false
    required: [tol, constr_viol_tol, max_iter, max_iter_warm, max_iter_coarse, warm_retry_line_search, warm_halvings, warm_torque_restart, warm_retry_restoration, warm_gap_max, warm_bound_push, refine_bound_push, max_iter_regrid, linear_solver, objective_scale, mu_strategy, line_search_cold, line_search_warm,
               print_level, compile, cache_dir]
    properties:
      tol: {$ref: "#/definitions/pos"}
      constr_viol_tol: {$ref: "#/definitions/pos"}
      max_iter: {type: integer, minimum: 1}
      max_iter_warm: {type: integer, minimum: 1}
      max_iter_coarse: {type: integer, minimum: 1, description: "CoT stage on guess.coarse_grid"}
      warm_halvings: {type: integer, minimum: 0, description: "a failed warm step is retried as two half steps of speed (each from the one before), recursively this deep; 0: no retry"}
      warm_torque_restart: {type: boolean, description: "after its half steps, solve a failed warm step afresh from the squared-torque stage at the neighbour's point"}
      warm_retry_restoration: {type: boolean, description: "retry a failed warm step from Ipopt's restoration phase"}
      warm_gap_max: {type: number, minimum: 0, description: "m/s; after a failed neighbour, a warm step whose nearest converged speed is farther than this is recorded as Not_Attempted instead of solved"}
      warm_bound_push: {type: number, exclusiveMinimum: 0, maximum: 0.1, description: "Ipopt warm_start_bound_push, _mult_bound_push and _slack_bound_push of a warm step"}
      refine_bound_push: {type: number, exclusiveMinimum: 0, maximum: 0.5, description: "Ipopt bound_push, bound_frac, slack_bound_push and slack_bound_frac from a converged point of another grid"}
      max_iter_regrid: {type: integer, minimum: 1, description: "Ipopt max_iter from a converged solution resampled onto another grid (no multipliers to carry over), e.g. the mesh check"}
      warm_retry_line_search: {type: boolean, description: "retry a failed warm step once with the other line search (filter or cg-penalty) before its halves"}
      linear_solver: {type: string, enum: [mumps]}
      objective_scale: {$ref: "#/definitions/pos", description: "Ipopt obj_scaling_factor"}
      mu_strategy: {type: string, enum: [monotone, adaptive]}
      line_search_cold: {type: string, enum: [filter, cg-penalty], description: "Ipopt line_search_method from a guess"}
      line_search_warm: {type: string, enum: [filter, cg-penalty], description: "Ipopt line_search_method from a neighbour (with multipliers)"}
      print_level: {type: integer, minimum: 0, maximum: 12}
      compile: {type: boolean}
      cache_dir: {type: string}
  verify:
    type: object
    additionalProperties: false
    required: [dynamics_residual, foot_height, foot_slip, foot_speed, consistency, impact,
               force, limits, periodicity, cot_agreement, cot_interpolated, momentum,
               solver_box]
    properties:
      dynamics_residual: {$ref: "#/definitions/pos"}
      foot_height: {$ref: "#/definitions/pos"}
      foot_slip: {$ref: "#/definitions/pos"}
      foot_speed: {$ref: "#/definitions/pos"}
      consistency: {$ref: "#/definitions/pos"}
      impact: {$ref: "#/definitions/pos"}
      force: {$ref: "#/definitions/pos"}
      limits: {$ref: "#/definitions/pos"}
      periodicity: {$ref: "#/definitions/pos"}
      cot_agreement: {$ref: "#/definitions/pos"}
      cot_interpolated: {$ref: "#/definitions/pos"}
      momentum: {$ref: "#/definitions/pos"}
      solver_box: {$ref: "#/definitions/pos", description: "fraction of the solver-only boxes"}
  polish:
    description: the stages after a gait's chains (gallop polish, gallop mesh-check)
    type: object
    additionalProperties: false
    required: [basin_threshold, rounds, retry_chain_ends, mesh_low_speed]
    properties:
      basin_threshold: {type: number, minimum: 0, description: "relative CoT above the neighbours' line"}
      rounds: {type: integer, minimum: 1}
      retry_chain_ends: {type: boolean}
      mesh_low_speed: {$ref: "#/definitions/pos", description: "m/s"}
  validation:
    type: object
    additionalProperties: false
    properties:
      torso_speed: {$ref: "#/definitions/pos"}
      diagram_speed: {$ref: "#/definitions/pos"}
  simulation:
    description: MuJoCo validation under the QP tracking controller
    type: object
    additionalProperties: false
    required: [speeds, strides, timestep, control_period, contact_solref, kp, kd, x_feedback, foot_placement,
               w_base, w_contact, w_force, w_torque, fall_height, fall_angle_deg]
    properties:
      speeds: {type: array, items: {$ref: "#/definitions/pos"}, description: "m/s"}
      strides: {type: integer, minimum: 1}
      timestep: {$ref: "#/definitions/pos", description: "s"}
      control_period: {$ref: "#/definitions/pos", description: "s"}
      contact_solref: {type: array, minItems: 2, maxItems: 2, items: {$ref: "#/definitions/pos"},
                       description: "MuJoCo solref: time constant (s), damping ratio"}
      kp: {type: number, minimum: 0, description: "1/s^2"}
      kd: {type: number, minimum: 0, description: "1/s"}
      x_feedback: {type: number, minimum: 0, maximum: 1, description: "share of kp on the base's forward position error"}
      foot_placement: {type: number, minimum: 0, description: "s: a swing foot moves by this times the base's velocity error"}
      w_base: {type: number, minimum: 0, description: "QP weight of the base's accelerations, a joint's = 1"}
      w_contact: {type: number, minimum: 0}
      w_force: {type: number, minimum: 0}
      w_torque: {type: number, minimum: 0}
      fall_height: {$ref: "#/definitions/pos", description: "m"}
      fall_angle_deg: {$ref: "#/definitions/pos"}
