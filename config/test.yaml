# Small study for CI and quick checks: 2 gaits, 3 speeds around the seed, coarse grid.
# Merged over config.yaml (snakemake --configfile config/test.yaml, gallop --config).
results_dir: results-test   # not the study's results/, which a clone carries
gaits: [RG2, TG2]
speeds: {start: 1.9, stop: 2.1, step: 0.1, seed: 2.0, search_min: 0.1, search_max: 8.0}
# 4/2, not 3/2: on 3/2 TG2's seed hid 10.1% of its power between the 4 + 1 power
# points (over verify's 10%) and, with 8 + 1, RG2-FL's converged to CoT 0.43 with a
# momentum imbalance of 0.82 m g T (docs/measurements.md, 2026-12-17)
grid: {intervals_single: 4, intervals_other: 2}
# the coarse grid's form of the CoT (guess.coarse_power_abs): the smooth |p| takes
# thousands of iterations here (TG2 at 2 m/s stopped at 3000), the slack form 600 or so
objective: {power_abs: slack, power_points: 4}
# one guess: a few minutes, not six times that; from 0.36 s RG2 converged to a point
# verify rejects once the IMU link's inertia was in the model (docs/measurements.md)
guess: {stride_periods: [0.42], mirror_twin: false}
# the default box (3e4) is too loose for so coarse a grid: TG2's 2 m/s seed converged to
# points that fail verify (momentum balance, CoT between nodes, stance feet), the
# optimiser spending accelerations the 3/2 grid cannot resolve; 1e4 passed
bounds: {acceleration: 1.0e+4}
validation: {torso_speed: 2.0, diagram_speed: 2.0}
# the mesh check at one speed per gait (the highest, 2.1 m/s), stopped after 300
# iterations on the 8/4 grid: it exercises the stage; a converged check takes longer
polish: {mesh_low_speed: 2.1}
solver: {max_iter_regrid: 300}
verify:
  # the coarse grid's interpolated CoT is 8 to 9% above its quadrature (TG2, RG2 at 2 m/s);
  # this config exercises the pipeline, the default grid is held to config.yaml's 3%
  cot_interpolated: 0.10
