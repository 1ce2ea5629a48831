# Optuna study of monolithic Icarus on the varied-traffic multi-lane task: the same step
# budget per trial, the same evaluation schedule and the same number of trials as
# configs/tune_dqn_multilane_v1.yaml, so neither method of results/compare_multilane_v1 got more tuning.
#   icarus tune configs/tune_icarus_multilane_v1.yaml --workers 2   # -> runs/tune/icarus_multilane_v1/best.yaml
# (committed: results/tune/icarus_multilane_v1/)
# Trials train on seeds 1000.. and are scored on the runs' `tuning` laps, not on the comparison's.
base: icarus_multilane.yaml
name: icarus_multilane_v1
env:
  id: pharos-multilane-v1
budget: {timesteps: 10000}                # compare_multilane_v1's budget, as every DQN trial
evaluation: {interval: 1000, episodes: 3} # compare_multilane_v1's schedule; the pruner sees these laps
output: {checkpoint_interval: 0, plot: false}
search:
  agent.alpha: {low: 0.05, high: 1.0, log: true}
  agent.gamma: {low: 0.8, high: 0.999}
  agent.epsilon: {low: 0.01, high: 0.3, log: true}
  agent.planning_limit: {choices: [1, 5, 10, 50]}
tune:
  trials: 8             # as configs/tune_*_accel.yaml; fits ~30 CPU-minutes for the pair on 2 cores
  seeds: 1
  startup_trials: 5     # random trials first, then TPE models the other 3 (Optuna's 10 would leave it none)
  curve_weight: 0.5     # half final laps, half the learning curve: tuned for "steps to good driving" too
