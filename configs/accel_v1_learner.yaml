# Icarus on pharos-accel-v1 with the learner settings of docs/configuration.md's Icarus table, on
# configs/accel.yaml's percepts and bins (speed, gap ahead). What the pilots found
# (docs/results/highway_learners.md): configs/accel.yaml's collisions (0.14 a lap) came from a
# slower leader met in a state where the only tried command was "speed up" (+20 ft/s^2 valued 0.29,
# every other command never tried, still at 0, at 35 ft/s within 25 ft of a 33 ft/s leader), and
# from one lucky outcome standing for a bin that also holds collisions.
#   initial_q: -1          a never-tried command is worth less than any tried one that pays
#   untried_actions: avoid  ... and never wins a tie with one
#   model: counts          the mean of every outcome of a (state, command), not the last one: a bin
#                           covers leaders at 30..60 ft/s, whose outcomes differ
#   icarus train configs/accel_v1_learner.yaml
base: accel.yaml
name: accel_v1_learner
env:
  id: pharos-accel-v1
  config: {}
agent:
  initial_q: -1.0
  untried_actions: avoid
  model: counts
budget: {laps: null, timesteps: 20000}   # compare_accel_v1's budget (~160 laps) instead of the 8 laps
