# Tuned dqn for pharos-street-v1 (intersections): results/tune/dqn_street_v1/best.yaml (an Optuna study of 8 trials, configs/tune_dqn_street_v1.yaml;
# see docs/results/tuning.md), copied here unchanged below this header.
#   icarus train configs/tuned/dqn_street_v1.yaml
name: dqn_street_v1_tuned
env:
  id: pharos-street-v1
  config:
    road: {preset: intersections}
  kwargs: {}
agent:
  algorithm: dqn
  learning_rate: 0.0004991127718177154
  buffer_size: 15000
  learning_starts: 743
  batch_size: 128
  tau: 1.0
  gamma: 0.9112720335711771
  train_freq: 1
  gradient_steps: 1
  n_steps: 1
  target_update_interval: 124
  exploration_fraction: 0.05194191493948925
  exploration_initial_eps: 1.0
  exploration_final_eps: 0.031996659277090084
  max_grad_norm: 10.0
  policy_kwargs:
    net_arch: [256, 256]
    activation_fn: relu
  torch_num_threads: 1
budget: {timesteps: 30000, laps: null}
seed: 0
evaluation: {interval: 1000, episodes: 3}
output: {folder: 'runs/{name}-{seed}', checkpoint_interval: 0, plot: false}
