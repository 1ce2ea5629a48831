# The subsumption stack of configs/multilane_subsumption.yaml (a lane-change module above an
# acceleration module) with the settings the pilots on pharos-multilane-v1 picked, one change per
# failure they measured (docs/results/highway_learners.md, the commands and numbers):
# - lane change: never-tried commands lost to none and won ties at 0 (a rear-end followed a lane
#   change into an occupied lane); 3,024 states (gap ahead x lane x four side gaps) were too many for
#   10,000 steps: most states it drove greedily had no tried command. Now the four side gaps only
#   (144 states: it applies below 200 ft of gap ahead anyway, and a missing lane reads 0), its episode
#   ends where it stops applying (terminal_on_exit: a pass that clears the lane ahead is worth 0 after
#   it, not initial_q), initial Q -1 with tried commands first and the counts model.
# - acceleration: 49 speed bins, one per reachable speed (configs/accel.yaml's), instead of 12 sized
#   for the monolithic table (it cruised at 62.5 ft/s, not 65, which alone costs 4% of a lap); an
#   optimistic initial Q of 10 (above the best return, 0.315 / (1 - 0.95) = 6.3) with the counts model,
#   so every command of a visited state is tried: with -1 the first command that paid was kept (hold at
#   62.5 ft/s; hold at 60 ft/s 10 ft behind a car after one lucky try).
#   icarus train configs/multilane_v1_stack.yaml
name: multilane_v1_stack
env:
  id: pharos-multilane-v1
  config: {}
agent:
  algorithm: subsumption
  defaults: {longitudinal: 0.0, lateral: keep}
  discretizer:
    speed: {low: -1.25, high: 121.25, bins: 49}      # configs/accel.yaml's: one bin per reachable speed
    gap_ahead: [0, 25, 50, 100, 200, 350, 499.9, 501]
    gap_ahead_left: [0, 0.5, 50, 200, 501]            # 0 = no lane or a car alongside: its own bin
    gap_behind_left: [0, 0.5, 30, 501]
    gap_ahead_right: [0, 0.5, 50, 200, 501]
    gap_behind_right: [0, 0.5, 30, 501]
  layers:                                             # highest priority first
    - name: lane_change
      type: icarus
      channel: lateral
      percepts: [gap_ahead_left, gap_behind_left, gap_ahead_right, gap_behind_right]
      applicability: {percept: gap_ahead, below: 200}
      reward: {speed_limit: 0.0, longitudinal_filter: 0.0, constant: -0.33}   # as configs/multilane_subsumption.yaml
      terminal_on_exit: true
      learner: {alpha: 0.5, initial_q: -1.0, untried_actions: avoid, model: counts}
    - name: acceleration
      type: icarus
      channel: longitudinal
      percepts: [speed, gap_ahead]
      applicability: always
      reward: {lateral_filter: 0.0}
      learner: {alpha: 0.5, initial_q: 10.0, untried_actions: avoid, model: counts}
budget: {timesteps: 10000}                            # compare_multilane_v1's budget
seed: 0
evaluation: {interval: 1000, episodes: 1}
output: {folder: "runs/{name}-{seed}", checkpoint_interval: 5000, plot: true}
