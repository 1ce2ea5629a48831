# configs/street_stack.yaml without its car-following module (it never applies: speed is never below -1 ft/s).
#   icarus train configs/ablations/street_stack/no_car_following_module.yaml
base: ../../street_stack.yaml
name: street_stack_no_car_following_module
agent:
  layers: {2: {applicability: {any: [{percept: speed, below: -1.0}]}}}  # merged into the base's any:
