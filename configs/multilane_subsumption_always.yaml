# configs/multilane_subsumption.yaml with the lane-change module applicable always (the paper's "or always").
# The only difference is that layer's applicability; compare_multilane.yaml measures the choice.
#   icarus train configs/multilane_subsumption_always.yaml
base: multilane_subsumption.yaml
name: multilane_subsumption_always
agent:
  layers:
    0: {applicability: always}    # layer 0 (lane_change): the variant decides on every step
