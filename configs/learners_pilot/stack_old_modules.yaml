# ablation of configs/street_stack_v0.yaml: its learner settings on the old module set (stop_line within
# 150 ft on every light, with progress, above acceleration), configs/street_subsumption_intersections.yaml
# configs/street_subsumption.yaml on the intersections preset (3-4 signalised intersections with
# cross traffic, light traffic queueing at red): the road has no bends or speed signs, so the bend
# module and the acceleration module's speed_limit percept are left out (street_stack() for it;
# a test checks it).
#   python -m lab.cli train configs/street_subsumption_intersections.yaml
name: stack_old_modules
env:
  id: pharos-street-v0
  config: {road: {preset: intersections}}
agent:
  algorithm: subsumption
  defaults: {longitudinal: 0.0}
  discretizer:                      # icarus.default_bins.street_default_bins (= configs/icarus_street.yaml's)
    speed: [-0.1, 1.25, 6.25, 13.75, 21.25, 28.75, 33.75, 38.75, 41.25, 43.75, 48.75, 60.0, 121.0]
    gap_ahead: [0.0, 25.0, 50.0, 100.0, 200.0, 499.9, 501.0]
    distance_to_stop_line: [0.0, 10.0, 20.0, 30.0, 50.0, 80.0, 120.0, 150.0, 499.9, 501.0]
    stop_line_kind: [-0.5, 0.5, 1.5, 2.5]
    light_state: [-0.5, 0.5, 1.5, 2.5, 3.5]
    light_time: [0.0, 1.5, 3.0, 601.0]
  layers:
    - name: stop_line
      type: icarus
      channel: longitudinal
      percepts: [speed, gap_ahead, distance_to_stop_line, stop_line_kind, light_state, light_time]
      applicability: {percept: distance_to_stop_line, below: 150.0}
      reward: {progress: 0.01, speed_limit: -2.0, collision: -10.0, longitudinal_filter: 1.0, lateral_filter: 0.0,
               constant: -0.01, violation: -5.0, bend_speed: 0.0}
      learner: &learner {alpha: 0.5, initial_q: -1.0, untried_actions: avoid, model: counts}
    - name: acceleration
      type: icarus
      channel: longitudinal
      percepts: [speed, gap_ahead]
      applicability: always
      reward: {progress: 0.01, speed_limit: -2.0, collision: -10.0, longitudinal_filter: 1.0, lateral_filter: 0.0,
               constant: -0.01, violation: 0.0, bend_speed: 0.0}
      learner: *learner
budget: {timesteps: 20000}
seed: 0
evaluation: {interval: 1000, episodes: 1}
output: {folder: "runs/{name}-{seed}", checkpoint_interval: 5000, plot: true}
