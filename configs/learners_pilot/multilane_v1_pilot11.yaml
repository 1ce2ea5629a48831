# Eleventh pilot on pharos-multilane-v1 (the tenth's 5 seeds from 100; compare_multilane_v1's budget
# and schedule). In the tenth pilot's slow laps the stack followed a slower car 330 ft behind at
# 52.5 ft/s for 50 s: the lane-change module applies below 200 ft of gap only, and the acceleration
# module (which cannot see the leader's speed) held the gap in its 200-350 ft bin. Here the
# lane-change module applies below 350 ft (the next gap edge), also with the tenth pilot's
# through-the-lane-change condition.
#   nice -n 10 python -m lab.cli compare configs/learners_pilot/multilane_v1_pilot11.yaml --out runs/learners_pilot/multilane_v1_p11
name: multilane_v1_pilot11
env:
  id: pharos-multilane-v1
  config: {}
budget_timesteps: 10000
seeds: 5
first_seed: 100
evaluation_interval: 1000
evaluation_episodes: 3
final_episodes: 20
reference: rule_based
tolerance: 0.05
workers: 1
methods:
  stack_v1_below_350:
    experiment: ../multilane_v1_stack.yaml
    set: [agent.layers.0.applicability.below=350]
  stack_v1_below_350_through_lane_change:
    experiment: ../multilane_v1_stack.yaml
    set: ["agent.layers.0.applicability={any: [{percept: gap_ahead, below: 350}, {percept: lane_change_active, in: [1]}]}",
          "agent.layers.0.percepts=[gap_ahead_left, gap_behind_left, gap_ahead_right, gap_behind_right, lane_change_active]",
          "agent.discretizer.lane_change_active=[-0.5, 0.5, 1.5]"]
  rule_based:
    experiment: ../rule_based_multilane.yaml
