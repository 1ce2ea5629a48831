# Tuned icarus for pharos-accel-v0: results/tune/icarus_accel/best.yaml (an Optuna study of 8 trials, configs/tune_icarus_accel.yaml;
# see docs/results/tuning.md), copied here unchanged below this header.
#   icarus train configs/tuned/icarus_accel.yaml
name: icarus_accel_tuned
env:
  id: pharos-accel-v0
  config: {}
  kwargs: {}
agent:
  algorithm: icarus
  alpha: 0.37748419587127585
  gamma: 0.8809172971273155
  epsilon: 0.26079283961117844
  planning: prioritized_sweeping
  planning_limit: 50
  delta: 0.0001
  model: deterministic
  bias_from_past_experience: false
  discretizer:
    speed: {low: -1.25, high: 121.25, bins: 49}
    gap_ahead: [0.0, 25.0, 50.0, 100.0, 200.0, 350.0, 499.9, 501.0]
budget: {timesteps: 20000, laps: null}
seed: 0
evaluation: {interval: 500, episodes: 1}
output: {folder: 'runs/{name}-{seed}', checkpoint_interval: 0, plot: false}
