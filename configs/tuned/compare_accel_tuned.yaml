# compare_accel with the tuned methods beside the defaults: Icarus and DQN each tuned by an
# Optuna study of the same number of trials at the same step budget per trial (configs/tune_*_accel.yaml;
# results/tune/*_accel/), their best.yaml files copied here. Trials trained on seeds 1000.. and were
# scored on other laps: these comparison seeds and laps were never seen by the tuning.
#   icarus compare configs/tuned/compare_accel_tuned.yaml   # -> runs/compare_accel_tuned (committed: results/compare_accel_tuned)
name: compare_accel_tuned
env:
  id: pharos-accel-v0
  config: {}
budget_timesteps: 20000           # ~160 laps; DQN's exploration schedule is a fraction of this
seeds: 10
first_seed: 0
evaluation_interval: 500          # a greedy lap every 500 real steps: the learning curve
evaluation_episodes: 1
final_episodes: 3
reference: rule_based             # the paper's Ulysses role: what good driving scores here
tolerance: 0.05                   # good driving: lap time within 5% of the reference's
workers: 2
# steps to good driving: the first method's mean over the second's (a run that never gets there counts at the budget)
ratios:
  - [dqn_tuned, icarus_tuned]
  - [dqn_tuned, icarus]
methods:                          # the slow method first: its runs start first on the 2 workers
  dqn_tuned:
    experiment: dqn_accel.yaml
  icarus_tuned:
    experiment: icarus_accel.yaml
  icarus:
    experiment: ../accel.yaml
  rule_based:
    experiment: ../rule_based_accel.yaml
# The default DQN (../dqn_accel.yaml) is left out for machine time: its figures under this same protocol
# are results/compare_accel (seeds 0-9). Add `dqn: {experiment: ../dqn_accel.yaml}` to run it here too.
