# configs/compare_multilane_v1.yaml's task, budget, seeds, evaluation schedule and reference with the
# stack of configs/multilane_v1_stack.yaml beside the committed Icarus and stack rows (same run seeds,
# so the same training and held-out laps); the same stack with a pessimistic acceleration module
# (initial Q -1 there, as in the lane-change module: what optimism adds), with the lane-change module
# in charge until its lane change is over (every collision of stack_v1 here followed a lane change
# its module's episode had already ended on), and with the safety shield (filter.shield, beside: the
# target is for methods without it). DQN is left out: its rows are
# results/compare_multilane_v1's (deterministic, the same seeds). docs/results/highway_learners.md.
#   icarus compare configs/compare_multilane_v1_learners.yaml   # -> runs/compare_multilane_v1_learners (committed: results/compare_multilane_v1_learners)
name: compare_multilane_v1_learners
env:
  id: pharos-multilane-v1
  config: {}
budget_timesteps: 10000           # as compare_multilane_v1.yaml
seeds: 10
first_seed: 0
evaluation_interval: 1000
evaluation_episodes: 3
final_episodes: 20
reference: rule_based
tolerance: 0.05
workers: 1
# steps to good driving: the first method's mean over the second's (a run that never gets there counts at the budget)
ratios:
  - [subsumption_close_ahead, stack_v1]
methods:                          # the slow monolithic runs first
  icarus_monolithic:
    experiment: icarus_multilane.yaml
  icarus_tuned:
    experiment: tuned/icarus_multilane_v1.yaml
  subsumption_close_ahead:
    experiment: multilane_subsumption.yaml
  subsumption_always:
    experiment: multilane_subsumption_always.yaml
  stack_v1:
    experiment: multilane_v1_stack.yaml
  stack_v1_pessimistic:
    experiment: multilane_v1_stack.yaml
    set: [agent.layers.1.learner.initial_q=-1.0]
  stack_v1_through_lane_change:   # applies while a lane change is under way too (and reads lane_change_active)
    experiment: multilane_v1_stack.yaml
    set: ["agent.layers.0.applicability={any: [{percept: gap_ahead, below: 200}, {percept: lane_change_active, in: [1]}]}",
          "agent.layers.0.percepts=[gap_ahead_left, gap_behind_left, gap_ahead_right, gap_behind_right, lane_change_active]",
          "agent.discretizer.lane_change_active=[-0.5, 0.5, 1.5]"]
  stack_v1_shield:                # beside the target: the shield refuses a command after which a rear-end is unavoidable
    experiment: multilane_v1_stack.yaml
    env: {id: pharos-multilane-v1, config: {filter: {shield: true}}}
  rule_based:
    experiment: rule_based_multilane.yaml
