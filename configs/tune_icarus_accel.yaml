# Optuna study of Icarus on the acceleration task: the same step budget per trial, the same
# evaluation schedule and the same number of trials as configs/tune_dqn_accel.yaml, so that neither
# method of the tuned comparison (results/compare_accel_tuned) got more tuning than the other.
#   icarus tune configs/tune_icarus_accel.yaml            # -> runs/tune/icarus_accel/best.yaml (committed: results/tune/icarus_accel/)
# Trials train on seeds 1000.. and are scored on the runs' `tuning` laps, not on the comparison's.
base: accel.yaml
name: icarus_accel
budget: {laps: null, timesteps: 20000}    # compare_accel's budget, as every DQN trial
evaluation: {interval: 500, episodes: 1}  # compare_accel's schedule; the pruner sees these laps
output: {checkpoint_interval: 0, plot: false}
search:
  agent.alpha: {low: 0.05, high: 1.0, log: true}
  agent.gamma: {low: 0.8, high: 0.999}
  agent.epsilon: {low: 0.01, high: 0.3, log: true}
  agent.planning_limit: {choices: [1, 5, 10, 50]}
tune:
  trials: 8             # chosen for a ~25-CPU-minute pair of studies on 2 cores (the machine was shared)
  seeds: 1
  startup_trials: 5     # random trials first, then TPE models the other 3 (Optuna's 10 would leave it none)
  curve_weight: 0.5     # half final laps, half the learning curve: tuned for "steps to good driving" too
