# configs/accel_v1_learner.yaml with an optimistic initial Q: 10, above the best return (a step at
# 65 ft/s pays 0.315, so 0.315 / (1 - 0.95) = 6.3), so every command of a visited state is tried
# before the learner settles (optimism under uncertainty, Sutton & Barto 2018, section 2.6); with
# the counts model an untried command stops looking good after its first tries.
#   icarus train configs/accel_v1_learner_optimistic.yaml
base: accel_v1_learner.yaml
name: accel_v1_learner_optimistic
agent:
  initial_q: 10.0
