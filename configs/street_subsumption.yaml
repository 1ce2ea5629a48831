# The street stack (paper section 5: "intersections with traffic and closely-spaced
# intersections"): a stop-line module (lights and stop signs) and a bend module above the paper's
# acceleration module, each an Icarus learner with its own percepts, applicability and reward.
# This is subsumption/street_layers.py's street_stack() for the mixed preset written out (a test
# checks it); docs/subsumption.md explains it.
#   python -m lab.cli train configs/street_subsumption.yaml
name: street_subsumption
env:
  id: pharos-street-v0
  config: {road: {preset: mixed}}   # signals, stop signs, bends, speed signs; light traffic obeying the rules
agent:
  algorithm: subsumption
  defaults: {longitudinal: 0.0}     # hold speed when no module applies (never: acceleration always does)
  discretizer:                      # icarus.default_bins.street_default_bins, shared by the modules
    speed: [-0.1, 1.25, 6.25, 13.75, 21.25, 28.75, 33.75, 38.75, 41.25, 43.75, 48.75, 60.0, 121.0]
    gap_ahead: [0.0, 25.0, 50.0, 100.0, 200.0, 499.9, 501.0]
    distance_to_stop_line: [0.0, 10.0, 20.0, 30.0, 50.0, 80.0, 120.0, 150.0, 499.9, 501.0]
    stop_line_kind: [-0.5, 0.5, 1.5, 2.5]
    light_state: [-0.5, 0.5, 1.5, 2.5, 3.5]
    light_time: [0.0, 1.5, 3.0, 601.0]
    distance_to_bend: [0.0, 0.5, 25.0, 50.0, 100.0, 200.0, 499.9, 501.0]
    bend_advisory_speed: [0.0, 25.0, 30.0, 35.0, 40.0, 45.0, 121.0]
    speed_limit: [0.0, 32.5, 37.5, 42.5, 132.0]
  layers:                           # highest priority first
    - name: stop_line
      type: icarus
      channel: longitudinal
      percepts: [speed, gap_ahead, distance_to_stop_line, stop_line_kind, light_state, light_time]
      applicability: {percept: distance_to_stop_line, below: 150.0}   # STOP_LINE_RANGE_FT
      reward: {progress: 0.01, speed_limit: -2.0, collision: -10.0, longitudinal_filter: 1.0, lateral_filter: 0.0,
               constant: -0.01, violation: -5.0, bend_speed: 0.0}
      learner: &learner {alpha: 0.5}
    - name: bend
      type: icarus
      channel: longitudinal
      percepts: [speed, gap_ahead, distance_to_bend, bend_advisory_speed]
      applicability: {percept: distance_to_bend, below: 100.0}        # BEND_RANGE_FT
      reward: {progress: 0.01, speed_limit: -2.0, collision: -10.0, longitudinal_filter: 1.0, lateral_filter: 0.0,
               constant: -0.01, violation: 0.0, bend_speed: -2.0}
      learner: *learner
    - name: acceleration
      type: icarus
      channel: longitudinal
      percepts: [speed, gap_ahead, speed_limit]
      applicability: always
      reward: {progress: 0.01, speed_limit: -2.0, collision: -10.0, longitudinal_filter: 1.0, lateral_filter: 0.0,
               constant: -0.01, violation: 0.0, bend_speed: 0.0}
      learner: *learner
budget: {timesteps: 20000}
seed: 0
evaluation: {interval: 1000, episodes: 1}
output: {folder: "runs/{name}-{seed}", checkpoint_interval: 5000, plot: true}
