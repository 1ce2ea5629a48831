# The street stack (docs/subsumption.md, "The street stack"): the paper's decomposition (section 5) on
# pharos-street-v1 with cross traffic. Four Icarus modules on the longitudinal channel, each on a few
# percepts with its own reward and applicability condition:
#   stop_line      applies on yellow or red while a stop at 20 ft/s^2 is still possible; no progress term
#   stop_sign      applies from 150 ft before a stop sign, and inside its junction while the cross gap
#                  is not enough to clear it; reads stopped_at_sign (opt-in percept: not yet stopped /
#                  stopped / in the junction without the gap), so a stop already made is a state and a
#                  gap not taken is paid for where it was taken
#   car_following  applies when closing on a leader
#   acceleration   always (free driving)
# Arbitration: most_cautious (the lowest applicable acceleration runs); every applicable module learns
# from the command that ran. Learner settings: counts world model; initial Q -1 with untried commands
# avoided in the three safety modules; in free driving an optimistic initial Q of 5 (above the most a
# state is worth there, 0.01 x 22 ft / (1 - 0.95) = 4.4) with untried commands taken at that value, so
# it tries accelerating where the command that ran was only ever a stop (Sutton & Barto 2018, 2.6).
# Each choice, with the pilot that led to it: docs/results/street_learners.md.
#   icarus train configs/street_stack.yaml
name: street_stack
env:
  id: pharos-street-v1
  config:
    road: {preset: intersections}
    percepts: [speed, gap_ahead, closing_speed, distance_to_stop_line, stop_line_kind, light_state,
               light_time, stopping_margin_ft, light_time_left_s, cross_gap_enough, stopped_at_sign]
agent:
  algorithm: subsumption
  defaults: {longitudinal: 0.0}
  arbitration: most_cautious
  learning: all_applicable
  discretizer:                      # pharos-street-v1's default bins on this preset (icarus/default_bins.py)
    speed: [-0.1, 1.25, 6.25, 13.75, 21.25, 28.75, 33.75, 38.75, 41.25, 43.75, 48.75, 60.0, 121.0]
    gap_ahead: [0.0, 5.0, 10.0, 15.0, 20.0, 25.0, 35.0, 50.0, 100.0, 200.0, 499.9, 501.0]
    closing_speed: [-132.0, -10.0, -2.5, 2.5, 5.0, 10.0, 20.0, 132.0]
    distance_to_stop_line: [0.0, 10.0, 20.0, 30.0, 50.0, 80.0, 120.0, 150.0, 499.9, 501.0]
    stop_line_kind: [-0.5, 0.5, 1.5, 2.5]
    light_state: [-0.5, 0.5, 1.5, 2.5, 3.5]
    light_time: [0.0, 1.5, 3.0, 601.0]
    stopping_margin_ft: [-400.0, -20.0, -10.0, -5.0, 0.0, 5.0, 10.0, 20.0, 40.0, 80.0, 150.0, 499.9, 501.0]
    light_time_left_s: [-0.5, 0.01, 1.0, 2.0, 3.0, 61.0]
    cross_gap_enough: [-0.5, 0.5, 1.5, 2.5]
    stopped_at_sign: [-0.5, 0.5, 1.5, 2.5, 3.5, 4.5]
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
      reward: &stop_reward {progress: 0.0, speed_limit: -2.0, collision: -10.0, longitudinal_filter: 1.0,
                            lateral_filter: 0.0, constant: -0.01, violation: 0.0, violation_committed: -5.0,
                            bend_speed: 0.0}
      terminal_on_exit: true
      learner: &learner {alpha: 0.5, initial_q: -1.0, untried_actions: avoid, model: counts}
    - name: stop_sign
      type: icarus
      channel: longitudinal
      percepts: [speed, distance_to_stop_line, cross_gap_enough, stopped_at_sign]
      applicability:
        any:
          - all: [{percept: stop_line_kind, in: [2]}, {percept: distance_to_stop_line, below: 150.0}]
          - {percept: stopped_at_sign, in: [4]}
      reward: *stop_reward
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
budget: {timesteps: 30000}
seed: 0
evaluation: {interval: 1000, episodes: 1}
output: {folder: "runs/{name}-{seed}", checkpoint_interval: 5000, plot: true}
