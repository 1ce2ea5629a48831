# Optuna study of SB3's DQN on the varied-traffic multi-lane task: the same step budget per
# trial, the same evaluation schedule and the same number of trials as configs/tune_icarus_multilane_v1.yaml.
# The ranges are configs/tune_dqn_accel.yaml's, which bracket highway-env's published settings.
#   icarus tune configs/tune_dqn_multilane_v1.yaml --workers 2   # -> runs/tune/dqn_multilane_v1/best.yaml
# (committed: results/tune/dqn_multilane_v1/)
# Trials train on seeds 1000.. and are scored on the runs' `tuning` laps, not on the comparison's.
base: dqn_multilane.yaml
name: dqn_multilane_v1
env:
  id: pharos-multilane-v1
budget: {timesteps: 10000}                # compare_multilane_v1's budget, as every Icarus trial
evaluation: {interval: 1000, episodes: 3} # compare_multilane_v1's schedule; the pruner sees these laps
output: {checkpoint_interval: 0, plot: false}
search:
  agent.learning_rate: {low: 1.0e-4, high: 3.0e-3, log: true}
  agent.gamma: {low: 0.9, high: 0.999}
  agent.exploration_fraction: {low: 0.05, high: 0.5}
  agent.exploration_final_eps: {low: 0.01, high: 0.1, log: true}
  agent.target_update_interval: {low: 50, high: 2000, log: true}
  agent.learning_starts: {low: 100, high: 2000, log: true}
  agent.batch_size: {choices: [32, 64, 128]}
  agent.train_freq: {choices: [1, 4]}
tune:
  trials: 8             # as configs/tune_*_accel.yaml
  seeds: 1
  startup_trials: 5
  curve_weight: 0.5
