# Optuna study of SB3's DQN on pharos-street-v1's intersections preset, at the street comparison's
# budget and evaluation schedule (configs/compare_street_v1.yaml). The ranges are
# configs/tune_dqn_accel.yaml's, which bracket highway-env's published settings.
#   icarus tune configs/tune_dqn_street_v1.yaml --workers 2   # -> runs/tune/dqn_street_v1/best.yaml
# (committed: results/tune/dqn_street_v1/)
# Trials train on seeds 1000.. and are scored on the runs' `tuning` laps, not on the comparison's.
base: dqn_street_v1.yaml
name: dqn_street_v1
budget: {timesteps: 30000}                # compare_street_v1's budget
evaluation: {interval: 1000, episodes: 3} # compare_street_v1's schedule; the pruner sees these laps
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
  trials: 8             # as configs/tune_dqn_multilane_v1.yaml
  seeds: 1
  startup_trials: 5
  curve_weight: 0.5
  rule_violation_penalty_s: 60.0   # a red light or a stop sign run costs what a collision does
