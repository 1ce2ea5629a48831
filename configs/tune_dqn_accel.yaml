# Optuna study of SB3's DQN on the acceleration task: the same step budget per trial, the same
# evaluation schedule and the same number of trials as configs/tune_icarus_accel.yaml. Any SB3 DQN keyword
# of baselines/dqn_config.py can be searched; the ranges bracket highway-env's published settings.
#   icarus tune configs/tune_dqn_accel.yaml               # -> runs/tune/dqn_accel/best.yaml (committed: results/tune/dqn_accel/)
# Trials train on seeds 1000.. and are scored on the runs' `tuning` laps, not on the comparison's.
base: dqn_accel.yaml
name: dqn_accel
budget: {timesteps: 20000}                # compare_accel's budget, as every Icarus trial
evaluation: {interval: 500, episodes: 1}  # compare_accel's schedule; the pruner sees these laps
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
  trials: 8             # chosen for a ~25-CPU-minute pair of studies on 2 cores (the machine was shared)
  seeds: 1
  startup_trials: 5     # random trials first, then TPE models the other 3 (Optuna's 10 would leave it none)
  curve_weight: 0.5     # half final laps, half the learning curve: tuned for "steps to good driving" too
