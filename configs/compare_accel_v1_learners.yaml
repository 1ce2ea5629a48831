# configs/compare_accel_v1.yaml's task, budget, seeds, evaluation schedule and reference with the
# Icarus learner settings as methods beside the committed Icarus rows (same run seeds, so the same
# training and held-out laps): pessimistic initial Q with tried commands first and the counts model
# (configs/accel_v1_learner.yaml), the same with an optimistic initial Q
# (configs/accel_v1_learner_optimistic.yaml), with closing speed as a percept
# (configs/accel_v1_closing.yaml), and the first with the safety shield (filter.shield, beside: the
# target is for methods without it). DQN and PPO are left out: their rows are
# results/compare_accel_v1's (deterministic, the same seeds). docs/results/highway_learners.md.
#   icarus compare configs/compare_accel_v1_learners.yaml   # -> runs/compare_accel_v1_learners (committed: results/compare_accel_v1_learners)
name: compare_accel_v1_learners
env:
  id: pharos-accel-v1
  config: {}
budget_timesteps: 20000           # as compare_accel_v1.yaml
seeds: 10
first_seed: 0
evaluation_interval: 2000
evaluation_episodes: 3
final_episodes: 20
reference: rule_based
tolerance: 0.05
workers: 1
# steps to good driving: the first method's mean over the second's (a run that never gets there counts at the budget)
ratios:
  - [icarus, icarus_learner]
  - [icarus, icarus_learner_optimistic]
methods:
  icarus:
    experiment: accel.yaml
  icarus_bias:
    experiment: accel_bias.yaml
  icarus_learner:
    experiment: accel_v1_learner.yaml
  icarus_learner_optimistic:
    experiment: accel_v1_learner_optimistic.yaml
  icarus_closing:
    experiment: accel_v1_closing.yaml
    env: {id: pharos-accel-v1, config: {percepts: [speed, gap_ahead, closing_speed]}}
  icarus_learner_shield:          # beside the target: the shield refuses a command after which a rear-end is unavoidable
    experiment: accel_v1_learner.yaml
    env: {id: pharos-accel-v1, config: {filter: {shield: true}}}
  rule_based:
    experiment: rule_based_accel.yaml
