# Ablation of the street stack (configs/street_stack.yaml) on pharos-street-v1 `intersections`,
# 5 seeds x 30,000 steps: one row per change, each the full stack with one thing changed (learner
# settings in all four modules, the module set, arbitration, who learns, the shield, each percept).
# Evaluations every 5,000 steps (steps to good driving is that coarse here); 20 held-out laps per run.
#   nice -n 5 icarus compare configs/compare_street_stack_ablation.yaml   # -> runs/ (committed: results/street_stack_ablation)
name: street_stack_ablation
env:
  id: pharos-street-v1
  config: &env
    road: {preset: intersections}
    percepts: [speed, gap_ahead, closing_speed, distance_to_stop_line, stop_line_kind, light_state,
               light_time, stopping_margin_ft, light_time_left_s, cross_gap_enough, stopped_at_sign]
budget_timesteps: 30000
seeds: 5
first_seed: 0
evaluation_interval: 5000
evaluation_episodes: 3
final_episodes: 20
reference: rule_based
tolerance: 0.05
workers: 2
methods:
  street_stack:
    experiment: street_stack.yaml
  initial_q_0:
    experiment: street_stack.yaml
    set: [agent.layers.0.learner.initial_q=0.0, agent.layers.1.learner.initial_q=0.0, agent.layers.2.learner.initial_q=0.0, agent.layers.3.learner.initial_q=0.0]
  untried_actions_value:
    experiment: street_stack.yaml
    set: [agent.layers.0.learner.untried_actions=value, agent.layers.1.learner.untried_actions=value, agent.layers.2.learner.untried_actions=value, agent.layers.3.learner.untried_actions=value]
  deterministic_model:
    experiment: street_stack.yaml
    set: [agent.layers.0.learner.model=deterministic, agent.layers.1.learner.model=deterministic, agent.layers.2.learner.model=deterministic, agent.layers.3.learner.model=deterministic]
  no_stop_sign_module:
    experiment: ablations/street_stack/no_stop_sign_module.yaml
  no_car_following_module:
    experiment: ablations/street_stack/no_car_following_module.yaml
  priority_arbitration:
    experiment: street_stack.yaml
    set: [agent.arbitration=priority]
  winner_learns:
    experiment: street_stack.yaml
    set: [agent.learning=winner]
  with_shield:
    experiment: street_stack.yaml
    env:
      id: pharos-street-v1
      config: {<<: *env, filter: {shield: true, shield_stop_signs: true}}
  without_stopped_at_sign:
    experiment: ablations/street_stack/without_stopped_at_sign.yaml
  without_cross_gap_enough:
    experiment: ablations/street_stack/without_cross_gap_enough.yaml
  without_closing_speed:
    experiment: ablations/street_stack/without_closing_speed.yaml
  without_stopping_margin:
    experiment: ablations/street_stack/without_stopping_margin.yaml
  without_light_time_left:
    experiment: ablations/street_stack/without_light_time_left.yaml
  stop_sign_through_every_junction:
    experiment: street_stack.yaml
    set: ["agent.layers.1.applicability={any: [{all: [{percept: stop_line_kind, in: [2]}, {percept: distance_to_stop_line, below: 150.0}]}, {percept: stopped_at_sign, in: [3, 4]}]}"]
  stop_sign_not_in_junctions:
    experiment: street_stack.yaml
    set: ["agent.layers.1.applicability={any: [{all: [{percept: stop_line_kind, in: [2]}, {percept: distance_to_stop_line, below: 150.0}]}]}"]
  pessimistic_free_driving:
    experiment: street_stack.yaml
    set: [agent.layers.3.learner.initial_q=-1.0, agent.layers.3.learner.untried_actions=avoid]
  rule_based:
    experiment: rule_based_street_v1.yaml
