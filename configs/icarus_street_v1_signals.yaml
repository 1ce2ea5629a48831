# configs/icarus_street_v1.yaml on a street with signals only (closely_spaced: no stop sign, so
# neither cross_gap_enough nor stopped_at_sign; 12 x 11 x 7 x 12 x 4 = 44,352 states).
# Monolithic Icarus on pharos-street-v1 (intersections) with the street stack's learner settings
# (initial Q -1, untried commands avoided, counts world model): one Q-table over the 7 accelerations
# on the percepts the stack's modules read that fit one table (12 x 11 x 7 x 12 x 4 x 3 x 5 =
# 1.33M states; all of v1's percepts would exceed the 50M-entry limit), the env's own reward.
#   icarus train configs/icarus_street_v1_signals.yaml
name: icarus_street_v1_signals
env:
  id: pharos-street-v1
  config:
    road: {preset: closely_spaced}
    percepts: [speed, gap_ahead, closing_speed, stopping_margin_ft, light_state]
agent:
  algorithm: icarus
  alpha: 0.5
  initial_q: -1.0
  untried_actions: avoid
  model: counts
  discretizer:
    speed: [-0.1, 1.25, 6.25, 13.75, 21.25, 28.75, 33.75, 38.75, 41.25, 43.75, 48.75, 60.0, 121.0]
    gap_ahead: [0.0, 5.0, 10.0, 15.0, 20.0, 25.0, 35.0, 50.0, 100.0, 200.0, 499.9, 501.0]
    closing_speed: [-132.0, -10.0, -2.5, 2.5, 5.0, 10.0, 20.0, 132.0]
    stopping_margin_ft: [-400.0, -20.0, -10.0, -5.0, 0.0, 5.0, 10.0, 20.0, 40.0, 80.0, 150.0, 499.9, 501.0]
    light_state: [-0.5, 0.5, 1.5, 2.5, 3.5]
budget: {timesteps: 30000}
seed: 0
evaluation: {interval: 1000, episodes: 1}
output: {folder: "runs/{name}-{seed}", checkpoint_interval: 5000, plot: true}
