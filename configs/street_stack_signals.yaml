# configs/street_stack.yaml on a street with signals only (the closely_spaced preset: no stop signs,
# so neither the stop-sign module nor its percepts cross_gap_enough / stopped_at_sign): the stop-line,
# car-following and free-driving modules, with the same rewards and learner settings.
#   icarus train configs/street_stack_signals.yaml
base: street_stack.yaml
name: street_stack_signals
env:
  config:
    road: {preset: closely_spaced}
    percepts: [speed, gap_ahead, closing_speed, distance_to_stop_line, stop_line_kind, light_state,
               light_time, stopping_margin_ft, light_time_left_s]
agent:
  discretizer:
    speed: [-0.1, 1.25, 6.25, 13.75, 21.25, 28.75, 33.75, 38.75, 41.25, 43.75, 48.75, 60.0, 121.0]
    gap_ahead: [0.0, 5.0, 10.0, 15.0, 20.0, 25.0, 35.0, 50.0, 100.0, 200.0, 499.9, 501.0]
    closing_speed: [-132.0, -10.0, -2.5, 2.5, 5.0, 10.0, 20.0, 132.0]
    distance_to_stop_line: [0.0, 10.0, 20.0, 30.0, 50.0, 80.0, 120.0, 150.0, 499.9, 501.0]
    stop_line_kind: [-0.5, 0.5, 1.5, 2.5]
    light_state: [-0.5, 0.5, 1.5, 2.5, 3.5]
    light_time: [0.0, 1.5, 3.0, 601.0]
    stopping_margin_ft: [-400.0, -20.0, -10.0, -5.0, 0.0, 5.0, 10.0, 20.0, 40.0, 80.0, 150.0, 499.9, 501.0]
    light_time_left_s: [-0.5, 0.01, 1.0, 2.0, 3.0, 61.0]
  layers:
    - name: stop_line
      type: icarus
      channel: longitudinal
      percepts: [speed, stopping_margin_ft, light_state, light_time_left_s]
      applicability:
        all:
          - {percept: light_state, in: [2, 3]}
          - {percept: distance_to_stop_line, below: 150.0}
          - {percept: stopping_margin_ft, at_least: 0.0}
      reward: {progress: 0.0, speed_limit: -2.0, collision: -10.0, longitudinal_filter: 1.0, lateral_filter: 0.0,
               constant: -0.01, violation: 0.0, violation_committed: -5.0, bend_speed: 0.0}
      terminal_on_exit: true
      learner: &learner {alpha: 0.5, initial_q: -1.0, untried_actions: avoid, model: counts}
    - name: car_following
      type: icarus
      channel: longitudinal
      percepts: [speed, gap_ahead, closing_speed]
      applicability:
        any:
          - {percept: gap_ahead, below: 50.0}
          - all: [{percept: gap_ahead, below: 200.0}, {percept: closing_speed, above: -2.5}]
      reward: &drive_reward {progress: 0.01, speed_limit: -2.0, collision: -10.0, longitudinal_filter: 1.0,
                             lateral_filter: 0.0, constant: -0.01, violation: 0.0, violation_committed: -5.0,
                             bend_speed: 0.0}
      terminal_on_exit: true
      learner: *learner
    - name: acceleration
      type: icarus
      channel: longitudinal
      percepts: [speed, gap_ahead]
      applicability: always
      reward: *drive_reward
      learner: {alpha: 0.5, initial_q: 5.0, untried_actions: value, model: counts}
