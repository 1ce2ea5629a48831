# configs/street_stack.yaml with untried commands taken at their value (initial Q -1) in the three
# safety modules instead of avoided: the ablation's best single change (configs/compare_street_stack_ablation.yaml,
# seeds 0-4: 73% good held-out laps against the stack's 55%), run on 10 seeds in configs/compare_street_v1.yaml.
#   icarus train configs/street_stack_untried_value.yaml
base: street_stack.yaml
name: street_stack_untried_value
agent:
  layers:
    0: {learner: {untried_actions: value}}
    1: {learner: {untried_actions: value}}
    2: {learner: {untried_actions: value}}
