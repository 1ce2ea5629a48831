# configs/street_stack.yaml without its stop-sign module (it never applies: speed is never below -1 ft/s).
#   icarus train configs/ablations/street_stack/no_stop_sign_module.yaml
base: ../../street_stack.yaml
name: street_stack_no_stop_sign_module
agent:
  layers: {1: {applicability: {any: [{percept: speed, below: -1.0}]}}}  # merged into the base's any:
