# configs/street_stack.yaml without the light_time_left_s percept in the stop-line module.
#   icarus train configs/ablations/street_stack/without_light_time_left.yaml
base: ../../street_stack.yaml
name: street_stack_without_light_time_left
agent:
  layers: {0: {percepts: [speed, stopping_margin_ft, light_state]}}
