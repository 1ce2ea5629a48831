# Tuned dqn for pharos-multilane-v1: results/tune/dqn_multilane_v1/best.yaml (an Optuna study of 8 trials, configs/tune_dqn_multilane_v1.yaml;
# see docs/results/tuning.md), copied here unchanged below this header.
#   icarus train configs/tuned/dqn_multilane_v1.yaml
name: dqn_multilane_v1_tuned
env:
  id: pharos-multilane-v1
  config: {}
  kwargs: {}
agent:
  algorithm: dqn
  learning_rate: 0.0004804641349751479
  buffer_size: 15000
  learning_starts: 1694
  batch_size: 32
  tau: 1.0
  gamma: 0.9772723884523591
  train_freq: 1
  gradient_steps: 1
  n_steps: 1
  target_update_interval: 84
  exploration_fraction: 0.10322349164101996
  exploration_initial_eps: 1.0
  exploration_final_eps: 0.04364364568214031
  max_grad_norm: 10.0
  policy_kwargs:
    net_arch: [256, 256]
    activation_fn: relu
  torch_num_threads: 1
budget: {timesteps: 10000, laps: null}
seed: 0
evaluation: {interval: 1000, episodes: 3}
output: {folder: 'runs/{name}-{seed}', checkpoint_interval: 0, plot: false}
