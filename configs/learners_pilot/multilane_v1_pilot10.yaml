# Tenth pilot on pharos-multilane-v1 (5 seeds from 100, none of the comparison's 0..9;
# compare_multilane_v1's budget and schedule). In the 10-seed comparison every collision of
# configs/multilane_v1_stack.yaml (8 in 200 held-out laps) followed a lane change, most into a car
# alongside (the side gap ahead or behind reading 0): with terminal_on_exit the lane-change module's
# episode ends as soon as the new lane's gap ahead reads 200 ft or more, before the lane change is
# over, so a collision while it completes is never charged to it ("left" next to a car valued -1.64
# against "keep" -2.09 after 11 tries). Here: (a) the stack as committed; (b) the module applies while
# a lane change is under way too, and reads lane_change_active; (c) without terminal_on_exit.
#   nice -n 10 python -m lab.cli compare configs/learners_pilot/multilane_v1_pilot10.yaml --out runs/learners_pilot/multilane_v1_p10
name: multilane_v1_pilot10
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
  stack_v1:
    experiment: ../multilane_v1_stack.yaml
  stack_v1_through_lane_change:
    experiment: ../multilane_v1_stack.yaml
    set: ["agent.layers.0.applicability={any: [{percept: gap_ahead, below: 200}, {percept: lane_change_active, in: [1]}]}",
          "agent.layers.0.percepts=[gap_ahead_left, gap_behind_left, gap_ahead_right, gap_behind_right, lane_change_active]",
          "agent.discretizer.lane_change_active=[-0.5, 0.5, 1.5]"]
  stack_v1_no_exit:
    experiment: ../multilane_v1_stack.yaml
    set: [agent.layers.0.terminal_on_exit=false]
  rule_based:
    experiment: ../rule_based_multilane.yaml
