# configs/accel_v1_learner.yaml with closing speed as a third percept (robot speed minus the
# leader's, pharos-accel-v1's opt-in `percepts`), so a bin no longer mixes a 30 ft/s leader with a
# 60 ft/s one. The table is kept small for the 20,000-step budget: 12 speed bins (the multi-lane
# configs', fine around the 66 ft/s limit), gaps fine below 50 ft, 7 closing bins (icarus.default_bins'
# CLOSING_SPEED_FINE_BINS): 12 x 9 x 7 = 756 states, against 8,232 on configs/accel.yaml's 49 speeds.
#   icarus train configs/accel_v1_closing.yaml
base: accel_v1_learner.yaml
name: accel_v1_closing
env:
  id: pharos-accel-v1
  config:
    percepts: [speed, gap_ahead, closing_speed]
agent:
  discretizer:
    speed: [0, 10, 20, 30, 40, 50, 58.75, 63.75, 66, 71.25, 80, 100, 121]
    gap_ahead: [0, 10, 20, 30, 50, 100, 200, 350, 499.9, 501]
    closing_speed: [-100, -10, -2.5, 2.5, 5, 10, 20, 100]
