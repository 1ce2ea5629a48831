# Every method on pharos-accel-v1: the paper's task with a random slower leader (200..1500 ft ahead,
# 30..60 ft/s) in half of the laps, drawn from the lap's seed, and a reward whose return ranks laps.
# Training laps and evaluation laps come from disjoint seed streams (lab/run/seeding.py); the final
# figures are on 20 held-out laps per run, judged per lap against the rule-based driver on the same lap.
#   icarus compare configs/compare_accel_v1.yaml   # -> runs/compare_accel_v1 (committed: results/compare_accel_v1)
name: compare_accel_v1
env:
  id: pharos-accel-v1
  config: {}
budget_timesteps: 20000           # as compare_accel.yaml (~160 laps)
seeds: 10
first_seed: 0
evaluation_interval: 2000         # 3 evaluation laps every 2,000 steps: the learning curve
evaluation_episodes: 3            # laps differ: a round is good when each of its 3 laps is good
final_episodes: 20                # held-out laps per run for the table (and as many training laps: the gap)
reference: rule_based
tolerance: 0.05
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
  ppo:                            # a second SB3 family: on-policy, SB3's defaults (configs/ppo_accel.yaml)
    experiment: ppo_accel.yaml
  rule_based:
    experiment: rule_based_accel.yaml
