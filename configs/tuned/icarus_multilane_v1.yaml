# Tuned monolithic icarus for pharos-multilane-v1: results/tune/icarus_multilane_v1/best.yaml (an Optuna study of 8 trials, configs/tune_icarus_multilane_v1.yaml;
# see docs/results/tuning.md), copied here unchanged below this header.
#   icarus train configs/tuned/icarus_multilane_v1.yaml
name: icarus_multilane_v1_tuned
env:
  id: pharos-multilane-v1
  config: {}
  kwargs: {}
agent:
  algorithm: icarus
  alpha: 0.4357502291733822
  gamma: 0.8754064439117553
  epsilon: 0.0934819603487218
  planning: prioritized_sweeping
  planning_limit: 50
  delta: 0.0001
  model: deterministic
  bias_from_past_experience: false
  discretizer:
    speed: [0.0, 10.0, 20.0, 30.0, 40.0, 50.0, 58.75, 63.75, 66.0, 71.25, 80.0, 100.0,
      121.0]
    gap_ahead: [0.0, 25.0, 50.0, 100.0, 200.0, 350.0, 499.9, 501.0]
    lane_index: [-0.5, 0.5, 1.5, 2.5]
    gap_ahead_left: [0.0, 0.5, 50.0, 200.0, 501.0]
    gap_behind_left: [0.0, 0.5, 30.0, 501.0]
    gap_ahead_right: [0.0, 0.5, 50.0, 200.0, 501.0]
    gap_behind_right: [0.0, 0.5, 30.0, 501.0]
budget: {timesteps: 10000, laps: null}
seed: 0
evaluation: {interval: 1000, episodes: 3}
output: {folder: 'runs/{name}-{seed}', checkpoint_interval: 0, plot: false}
