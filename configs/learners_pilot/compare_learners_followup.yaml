# The pilot's follow-up (3 seeds x 10,000 steps): the stop-line module without the `stoppable` test
# (configs/learners_pilot/stack_stays_on_red.yaml; why: its header), with and without the shield.
#   nice -n 10 python -m lab.cli compare configs/learners_pilot/compare_learners_followup.yaml --out runs/learners_pilot/followup
name: learners_followup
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
  stack_stays_on_red:
    experiment: stack_stays_on_red.yaml
  stack_stays_on_red_shield:
    experiment: stack_stays_on_red.yaml
    env:
      id: pharos-street-v0
      config: {<<: *env, filter: {shield: true}}
  stack_stays_on_red_all_learn:
    experiment: stack_stays_on_red.yaml
    set: [agent.learning=all_applicable]
  rule_based:
    experiment: ../rule_based_street.yaml
