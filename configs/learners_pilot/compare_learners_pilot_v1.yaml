# The pilot on pharos-street-v1 (3 seeds x 10,000 steps): one signal and one stop sign, no other
# traffic (intersection_no_traffic), the old stack (configs/street_subsumption_intersections.yaml's
# layers) against configs/street_stack_v1.yaml, with and without the shield.
#   nice -n 10 python -m lab.cli compare configs/learners_pilot/compare_learners_pilot_v1.yaml --out runs/learners_pilot/v1_intersection_no_traffic
name: learners_pilot_v1
env:
  id: pharos-street-v1
  config: &env
    road: {preset: intersection_no_traffic}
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
  new_stack_v1:
    experiment: ../street_stack_v1.yaml
  new_stack_v1_shield:
    experiment: ../street_stack_v1.yaml
    env:
      id: pharos-street-v1
      config: {<<: *env, filter: {shield: true}}
  rule_based:
    experiment: ../rule_based_street_v1.yaml
