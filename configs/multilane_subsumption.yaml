# The subsumption stack (paper section 5) on the multi-lane task: a lane-change module
# above an acceleration module, each an Icarus learner with its own percepts, channel and reward.
# This is the default stack (subsumption/stack_config.py) written out; docs/subsumption.md explains it.
#   icarus train configs/multilane_subsumption.yaml
name: multilane_subsumption
env:
  id: pharos-multilane-v0
  config: {}                      # 3 lanes, 6 zombies at 40/50 ft/s (docs/environment.md)
agent:
  algorithm: subsumption
  defaults:                       # a channel no applicable module claims
    longitudinal: 0.0             # hold speed
    lateral: keep                 # keep the lane
  discretizer:                    # shared by both modules (and by configs/icarus_multilane.yaml)
    speed: [0, 10, 20, 30, 40, 50, 58.75, 63.75, 66, 71.25, 80, 100, 121]   # docs/environment.md
    gap_ahead: [0, 25, 50, 100, 200, 350, 499.9, 501]   # 200 = the lane-change threshold below
    lane_index: [-0.5, 0.5, 1.5, 2.5]
    gap_ahead_left: [0, 0.5, 50, 200, 501]     # 0 = no lane or a car alongside: its own bin
    gap_behind_left: [0, 0.5, 30, 501]
    gap_ahead_right: [0, 0.5, 50, 200, 501]
    gap_behind_right: [0, 0.5, 30, 501]
  layers:                         # highest priority first
    - name: lane_change
      type: icarus
      channel: lateral            # keep / left / right
      percepts: [gap_ahead, lane_index, gap_ahead_left, gap_behind_left, gap_ahead_right, gap_behind_right]
      applicability: {percept: gap_ahead, below: 200}   # a (slower) vehicle close ahead
      reward:                     # the env's progress (0.01/ft) and collision (-10) terms, its lateral
        speed_limit: 0.0          # filter penalty as charged, shifted by the progress of a step at
        longitudinal_filter: 0.0  # the limit (-0.33), so being held up costs and passing pays
        constant: -0.33
      learner: &learner           # configs/accel.yaml's Icarus settings (the rest: icarus/config.py)
        alpha: 0.5
    - name: acceleration
      type: icarus
      channel: longitudinal       # the 7 accelerations
      percepts: [speed, gap_ahead]   # the paper's acceleration controller
      applicability: always
      reward:                     # the env's own longitudinal terms (defaults: the env's weights)
        lateral_filter: 0.0
      learner: *learner
budget: {timesteps: 30000}
seed: 0
evaluation: {interval: 1000, episodes: 1}
output: {folder: "runs/{name}-{seed}", checkpoint_interval: 5000, plot: true}
