# configs/street_stack.yaml without the cross_gap_enough percept in the stop-sign module.
#   icarus train configs/ablations/street_stack/without_cross_gap_enough.yaml
base: ../../street_stack.yaml
name: street_stack_without_cross_gap_enough
agent:
  layers: {1: {percepts: [speed, distance_to_stop_line, stopped_at_sign]}}
