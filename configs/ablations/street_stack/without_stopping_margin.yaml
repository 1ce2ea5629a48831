# configs/street_stack.yaml with the stop-line module reading distance_to_stop_line instead of
# stopping_margin_ft (its applicability still reads the margin).
#   icarus train configs/ablations/street_stack/without_stopping_margin.yaml
base: ../../street_stack.yaml
name: street_stack_without_stopping_margin
agent:
  layers: {0: {percepts: [speed, distance_to_stop_line, light_state, light_time_left_s]}}
