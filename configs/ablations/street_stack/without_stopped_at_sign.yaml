# configs/street_stack.yaml without the stopped_at_sign percept: the stop-sign module reads speed,
# distance and cross gap only, and applies from 150 ft before the sign to its line (not through the junction).
#   icarus train configs/ablations/street_stack/without_stopped_at_sign.yaml
base: ../../street_stack.yaml
name: street_stack_without_stopped_at_sign
agent:
  layers:
    1:
      percepts: [speed, distance_to_stop_line, cross_gap_enough]
      applicability: {any: [{all: [{percept: stop_line_kind, in: [2]}, {percept: distance_to_stop_line, below: 150.0}]}]}
