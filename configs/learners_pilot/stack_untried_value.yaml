# A street stack after the paper's decomposition (section 5), configured, not coded, on
# pharos-street-v0 (docs/subsumption.md, "The street stack"): highest priority first,
#   stop_line      a signal ahead is yellow or red and a stop before its line is still possible
#                  (distance - speed^2 / (2 x 20 ft/s^2) >= 0, the hardest braking); its own reward:
#                  violations, collisions and filter penalties, no progress term; its episode ends
#                  where it stops applying (terminal_on_exit);
#   stop_sign      a stop sign within 150 ft; a time cost per step so that it goes once it may;
#   car_following  closing on a leader (closer than 200 ft and closing faster than -2.5 ft/s, or
#                  closer than 50 ft): reads closing_speed, which the env config below adds;
#   acceleration   free driving, always.
# Learners: initial_q -1, never-tried actions avoided in a greedy choice, the counts world model.
# Options (off here): arbitration: most_cautious, learning: all_applicable.
#   ablation of configs/street_stack_v0.yaml: never-tried actions taken at their value (the paper's)
name: stack_untried_value
env:
  id: pharos-street-v0
  config:
    road: {preset: intersections}
    percepts: [speed, gap_ahead, closing_speed, distance_to_stop_line, stop_line_kind, light_state, light_time]
agent:
  algorithm: subsumption
  defaults: {longitudinal: 0.0}
  arbitration: priority
  learning: winner
  discretizer:                      # icarus.default_bins.street_default_bins, plus closing_speed's bins
    speed: [-0.1, 1.25, 6.25, 13.75, 21.25, 28.75, 33.75, 38.75, 41.25, 43.75, 48.75, 60.0, 121.0]
    gap_ahead: [0.0, 25.0, 50.0, 100.0, 200.0, 499.9, 501.0]
    closing_speed: [-132.0, -10.0, -2.5, 2.5, 10.0, 132.0]
    distance_to_stop_line: [0.0, 10.0, 20.0, 30.0, 50.0, 80.0, 120.0, 150.0, 499.9, 501.0]
    stop_line_kind: [-0.5, 0.5, 1.5, 2.5]
    light_state: [-0.5, 0.5, 1.5, 2.5, 3.5]
    light_time: [0.0, 1.5, 3.0, 601.0]
  layers:
    - name: stop_line
      type: icarus
      channel: longitudinal
      percepts: [speed, gap_ahead, distance_to_stop_line, light_state, light_time]
      applicability:
        all:
          - {percept: light_state, in: [2, 3]}
          - {percept: distance_to_stop_line, below: 150.0}
          - {stoppable: {distance: distance_to_stop_line, speed: speed, braking_ftps2: 20.0}}
      reward: {progress: 0.0, speed_limit: -2.0, collision: -10.0, longitudinal_filter: 1.0, lateral_filter: 0.0,
               constant: 0.0, violation: -5.0, bend_speed: 0.0}
      terminal_on_exit: true
      learner: &learner {alpha: 0.5, initial_q: -1.0, untried_actions: value, model: counts}
    - name: stop_sign
      type: icarus
      channel: longitudinal
      percepts: [speed, gap_ahead, distance_to_stop_line]
      applicability:
        all:
          - {percept: stop_line_kind, in: [2]}
          - {percept: distance_to_stop_line, below: 150.0}
      reward: {progress: 0.0, speed_limit: -2.0, collision: -10.0, longitudinal_filter: 1.0, lateral_filter: 0.0,
               constant: -0.01, violation: -5.0, bend_speed: 0.0}
      terminal_on_exit: true
      learner: *learner
    - name: car_following
      type: icarus
      channel: longitudinal
      percepts: [speed, gap_ahead, closing_speed]
      applicability:
        any:
          - {percept: gap_ahead, below: 50.0}
          - all: [{percept: gap_ahead, below: 200.0}, {percept: closing_speed, above: -2.5}]
      reward: {progress: 0.01, speed_limit: -2.0, collision: -10.0, longitudinal_filter: 1.0, lateral_filter: 0.0,
               constant: -0.01, violation: -5.0, bend_speed: 0.0}
      terminal_on_exit: true
      learner: *learner
    - name: acceleration
      type: icarus
      channel: longitudinal
      percepts: [speed, gap_ahead]
      applicability: always
      reward: {progress: 0.01, speed_limit: -2.0, collision: -10.0, longitudinal_filter: 1.0, lateral_filter: 0.0,
               constant: -0.01, violation: -5.0, bend_speed: 0.0}
      learner: *learner
budget: {timesteps: 10000}
seed: 0
evaluation: {interval: 1000, episodes: 1}
output: {folder: "runs/{name}-{seed}", checkpoint_interval: 5000, plot: true}
