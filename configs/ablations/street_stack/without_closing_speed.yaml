# configs/street_stack.yaml without the closing_speed percept in the car-following module (its
# applicability still reads it).
#   icarus train configs/ablations/street_stack/without_closing_speed.yaml
base: ../../street_stack.yaml
name: street_stack_without_closing_speed
agent:
  layers: {2: {percepts: [speed, gap_ahead]}}
