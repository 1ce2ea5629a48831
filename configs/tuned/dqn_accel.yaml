# Tuned dqn for pharos-accel-v0: results/tune/dqn_accel/best.yaml (an Optuna study of 8 trials, configs/tune_dqn_accel.yaml;
# see docs/results/tuning.md), copied here unchanged below this header.
#   icarus train configs/tuned/dqn_accel.yaml
name: dqn_accel_tuned
env:
  id: pharos-accel-v0
  config: {}
  kwargs: {}
agent:
  algorithm: dqn
  learning_rate: 0.0008378677612954152
  buffer_size: 15000
  learning_starts: 601
  batch_size: 128
  tau: 1.0
  gamma: 0.904604675525715
  train_freq: 1
  gradient_steps: 1
  n_steps: 1
  target_update_interval: 74
  exploration_fraction: 0.4242211287787846
  exploration_initial_eps: 1.0
  exploration_final_eps: 0.05813190594233297
  max_grad_norm: 10.0
  policy_kwargs:
    net_arch: [256, 256]
    activation_fn: relu
  torch_num_threads: 1
budget: {timesteps: 20000, laps: null}
seed: 0
evaluation: {interval: 500, episodes: 1}
output: {folder: 'runs/{name}-{seed}', checkpoint_interval: 0, plot: false}
