# The street comparison of configs/compare_street_v1.yaml on the `closely_spaced` preset, at 20,000 steps
# (a smaller budget than the intersections comparison's 30,000). DQN is the one tuned on `intersections`
# (configs/tuned/dqn_street_v1.yaml); PPO is left out here (the intersections comparison has it).
#   nice -n 5 icarus compare configs/compare_street_v1_closely_spaced.yaml   # -> runs/ (committed: results/compare_street_v1_closely_spaced)
name: compare_street_v1_closely_spaced
env:
  id: pharos-street-v1
  config: &env
    road: {preset: closely_spaced}
    percepts: [speed, gap_ahead, closing_speed, distance_to_stop_line, stop_line_kind, light_state, light_time, stopping_margin_ft, light_time_left_s]
budget_timesteps: 20000
seeds: 10
first_seed: 0
evaluation_interval: 1000
evaluation_episodes: 3
final_episodes: 20
reference: rule_based
tolerance: 0.05
workers: 2
ratios:
  - [dqn_tuned, street_stack]
methods:
  dqn_tuned:
    experiment: tuned/dqn_street_v1.yaml
  street_stack:
    experiment: street_stack_signals.yaml
  street_stack_shield:
    experiment: street_stack_signals.yaml
    env:
      id: pharos-street-v1
      config: {<<: *env, filter: {shield: true}}
  icarus_monolithic:
    experiment: icarus_street_v1_signals.yaml
    env:
      id: pharos-street-v1
      config:
        road: {preset: closely_spaced}
        percepts: [speed, gap_ahead, closing_speed, stopping_margin_ft, light_state]
  rule_based:
    experiment: rule_based_street_v1.yaml
