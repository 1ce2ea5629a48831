# Pilot: the sixth multi-lane pilot's stack (learner fixes; lane change on the four side gaps with
# terminal_on_exit; 49 speed bins in the acceleration module) with a car-following module between
# them on the longitudinal channel: closing speed (12 speed bins of its own, fine gaps), applying
# below 50 ft of gap or below 200 ft while closing (configs/street_stack_v1.yaml's condition).
#   used by configs/learners_pilot/multilane_v1_pilot7.yaml
name: multilane_stack_v1_follow
env:
  id: pharos-multilane-v1
  config:
    percepts: [speed, gap_ahead, lane_index, gap_ahead_left, gap_behind_left, gap_ahead_right,
               gap_behind_right, lane_change_active, closing_speed]
agent:
  algorithm: subsumption
  defaults: {longitudinal: 0.0, lateral: keep}
  discretizer:
    speed: {low: -1.25, high: 121.25, bins: 49}
    gap_ahead: [0, 25, 50, 100, 200, 350, 499.9, 501]
    gap_ahead_left: [0, 0.5, 50, 200, 501]
    gap_behind_left: [0, 0.5, 30, 501]
    gap_ahead_right: [0, 0.5, 50, 200, 501]
    gap_behind_right: [0, 0.5, 30, 501]
  layers:
    - name: lane_change
      type: icarus
      channel: lateral
      percepts: [gap_ahead_left, gap_behind_left, gap_ahead_right, gap_behind_right]
      applicability: {percept: gap_ahead, below: 200}
      reward: {speed_limit: 0.0, longitudinal_filter: 0.0, constant: -0.33}
      terminal_on_exit: true
      learner: {alpha: 0.5, initial_q: -1.0, untried_actions: avoid, model: counts}
    - name: car_following
      type: icarus
      channel: longitudinal
      percepts: [speed, gap_ahead, closing_speed]
      applicability:
        any:
          - {percept: gap_ahead, below: 50.0}
          - all: [{percept: gap_ahead, below: 200.0}, {percept: closing_speed, above: -2.5}]
      reward: {lateral_filter: 0.0}
      terminal_on_exit: true
      learner:
        alpha: 0.5
        initial_q: -1.0
        untried_actions: avoid
        model: counts
        discretizer:
          speed: [0, 10, 20, 30, 40, 50, 58.75, 63.75, 66, 71.25, 80, 100, 121]
          gap_ahead: [0, 10, 20, 30, 50, 100, 200, 501]
          closing_speed: [-132, -10, -2.5, 2.5, 5, 10, 20, 132]
    - name: acceleration
      type: icarus
      channel: longitudinal
      percepts: [speed, gap_ahead]
      applicability: always
      reward: {lateral_filter: 0.0}
      learner: {alpha: 0.5, initial_q: -1.0, untried_actions: avoid, model: counts}
budget: {timesteps: 10000}
seed: 0
evaluation: {interval: 1000, episodes: 1}
output: {folder: "runs/{name}-{seed}", checkpoint_interval: 5000, plot: false}
