# Every method on the paper's acceleration task: the same env, seeds and budget.
#   icarus compare configs/compare_accel.yaml   # -> runs/compare_accel (committed: results/compare_accel)
name: compare_accel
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
  - [dqn, icarus]
  - [dqn, icarus_bias]
methods:
  icarus:
    experiment: accel.yaml
  icarus_bias:
    experiment: accel_bias.yaml
  dqn:
    experiment: dqn_accel.yaml
  rule_based:
    experiment: rule_based_accel.yaml
