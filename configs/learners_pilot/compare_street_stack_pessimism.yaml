# Pilots against the street stack's two failures without the shield (docs/results/street_learners.md):
# a command tried once beating a well-tried one (Icarus' pessimism: the greedy choice maximises
# Q - c / sqrt(tries)) and untried successors valued -1 where a violation costs -5 (initial Q -5 in
# the stop-sign module). 3 seeds x 30,000 steps on pharos-street-v1 intersections.
#   nice -n 5 icarus compare configs/learners_pilot/compare_street_stack_pessimism.yaml --out runs/learners_pilot/street_stack_pessimism
name: street_stack_pessimism_pilot
env:
  id: pharos-street-v1
  config:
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
  pessimism_01:
    experiment: ../street_stack.yaml
    set: [agent.layers.0.learner.pessimism=0.1, agent.layers.1.learner.pessimism=0.1, agent.layers.2.learner.pessimism=0.1]
  pessimism_05:
    experiment: ../street_stack.yaml
    set: [agent.layers.0.learner.pessimism=0.5, agent.layers.1.learner.pessimism=0.5, agent.layers.2.learner.pessimism=0.5]
  stop_sign_initial_q_m5:
    experiment: ../street_stack.yaml
    set: [agent.layers.1.learner.initial_q=-5.0]
  stop_sign_pessimism_01:
    experiment: ../street_stack.yaml
    set: [agent.layers.1.learner.pessimism=0.1]
  rule_based:
    experiment: ../rule_based_street_v1.yaml
