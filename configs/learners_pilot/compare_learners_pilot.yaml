# A pilot (3 seeds x 10,000 steps, not the 10-seed comparison) of the street stack of
# configs/street_stack_v0.yaml against the old stack (configs/street_subsumption_intersections.yaml),
# with the safety shield, and one-change ablations, on held-out streets of pharos-street-v0's
# intersections preset. The env adds the closing_speed percept to the observation (the old stack
# does not read it, so it learns as before).
#   nice -n 10 python -m lab.cli compare configs/learners_pilot/compare_learners_pilot.yaml --out runs/learners_pilot
name: learners_pilot
env:
  id: pharos-street-v0
  config: &env
    road: {preset: intersections}
    percepts: [speed, gap_ahead, closing_speed, distance_to_stop_line, stop_line_kind, light_state, light_time]
budget_timesteps: 10000
seeds: 3
first_seed: 0
evaluation_interval: 2000
evaluation_episodes: 3
final_episodes: 20
reference: rule_based
tolerance: 0.05
workers: 2
methods:
  old_stack:
    experiment: ../street_subsumption_intersections.yaml
  new_stack:
    experiment: ../street_stack_v0.yaml
  new_stack_shield:
    experiment: ../street_stack_v0.yaml
    env:
      id: pharos-street-v0
      config: {<<: *env, filter: {shield: true}}
  new_stack_shield_braking_leader:
    experiment: ../street_stack_v0.yaml
    env:
      id: pharos-street-v0
      config: {<<: *env, filter: {shield: true, shield_leader_braking_ftps2: 19.7}}
  ablate_initial_q_0:
    experiment: stack_q0.yaml
  ablate_untried_value:
    experiment: stack_untried_value.yaml
  ablate_deterministic_model:
    experiment: stack_deterministic.yaml
  ablate_old_module_set:
    experiment: stack_old_modules.yaml
  option_most_cautious:
    experiment: ../street_stack_v0.yaml
    set: [agent.arbitration=most_cautious]
  option_all_applicable_learn:
    experiment: ../street_stack_v0.yaml
    set: [agent.learning=all_applicable]
  rule_based:
    experiment: ../rule_based_street.yaml
