# Pilot of configs/street_stack.yaml's arbitration and learning options on pharos-street-v1
# `intersections` (3 seeds x 30,000 steps), before the 10-seed comparison.
#   nice -n 5 icarus compare configs/learners_pilot/compare_street_stack_pilot.yaml --out runs/learners_pilot/street_stack
name: street_stack_pilot
env:
  id: pharos-street-v1
  config: &env
    road: {preset: intersections}
    percepts: [speed, gap_ahead, closing_speed, distance_to_stop_line, stop_line_kind, light_state,
               light_time, stopping_margin_ft, light_time_left_s, cross_gap_enough, stopped_at_sign]
budget_timesteps: 30000
seeds: 3
first_seed: 0
evaluation_interval: 5000
evaluation_episodes: 3
final_episodes: 20
reference: rule_based
tolerance: 0.05
workers: 2
methods:
  most_cautious_all_learn:
    experiment: ../street_stack.yaml
  stop_sign_collision_100:
    experiment: ../street_stack.yaml
    set: [agent.layers.1.reward.collision=-100.0]
  stop_modules_collision_100:
    experiment: ../street_stack.yaml
    set: [agent.layers.1.reward.collision=-100.0, agent.layers.0.reward.collision=-100.0, agent.layers.2.reward.collision=-100.0]
  rule_based:
    experiment: ../rule_based_street_v1.yaml
