# The street comparison on pharos-street-v1 `intersections` (3-4 junctions, signals and two-way stops
# with cross vehicles, other traffic queueing; every reset draws a new street from its seed, training
# and evaluation seeds disjoint, lab/run/seeding.py): the street stack (configs/street_stack.yaml)
# without and with the safety shield, the first v1 stack (configs/street_stack_v1.yaml), monolithic
# Icarus with the stack's learner settings, DQN tuned on this task and budget (configs/tuned/dqn_street_v1.yaml),
# PPO, and the rule-based expert: the reference for good driving (a lap within 5% of the expert's time
# on the same street, completed with no collision and no violation). Every method reads the stack's
# percepts (the env below), monolithic Icarus fewer (its table must fit).
#   nice -n 5 icarus compare configs/compare_street_v1.yaml   # -> runs/compare_street_v1 (committed: results/compare_street_v1)
name: compare_street_v1
env:
  id: pharos-street-v1
  config: &env
    road: {preset: intersections}
    percepts: [speed, gap_ahead, closing_speed, distance_to_stop_line, stop_line_kind, light_state,
               light_time, stopping_margin_ft, light_time_left_s, cross_gap_enough, stopped_at_sign]
budget_timesteps: 30000
seeds: 10
first_seed: 0
evaluation_interval: 1000         # 3 held-out streets every 1,000 steps: the learning curves
evaluation_episodes: 3
final_episodes: 20                # held-out streets per run for the table (and as many training streets: the gap)
reference: rule_based
tolerance: 0.05
workers: 2
ratios:                           # steps to good driving: the first method's mean over the second's
  - [dqn_tuned, street_stack]
  - [dqn_tuned, street_stack_untried_value]
methods:                          # the slow SB3 runs first: they start first on the 2 workers
  dqn_tuned:
    experiment: tuned/dqn_street_v1.yaml
  ppo:
    experiment: ppo_street_v1.yaml
  street_stack:
    experiment: street_stack.yaml
  street_stack_shield:
    experiment: street_stack.yaml
    env:
      id: pharos-street-v1
      config: {<<: *env, filter: {shield: true, shield_stop_signs: true}}
  street_stack_v1:
    experiment: street_stack_v1.yaml
  street_stack_untried_value:     # chosen after the ablation (seeds 0-4): seeds 5-9 are new to it
    experiment: street_stack_untried_value.yaml
  icarus_monolithic:
    experiment: icarus_street_v1.yaml
    env:
      id: pharos-street-v1
      config:
        road: {preset: intersections}
        percepts: [speed, gap_ahead, closing_speed, stopping_margin_ft, light_state, cross_gap_enough, stopped_at_sign]
  rule_based:
    experiment: rule_based_street_v1.yaml
