# Car following on the acceleration task: one zombie 300 ft ahead at 40 ft/s (the env's
# envs.acceleration_task.SLOWER_LEADER_CONFIG), so the speed limit is out of reach until the leader
# wraps to the start, and the gap to the next car (the paper's second percept) matters.
#   icarus train configs/accel_slow_leader.yaml
name: accel_slow_leader
env:
  id: pharos-accel-v0
  config:
    zombies: {count: 1, first_position_ft: 300.0, desired_speeds_ftps: [40.0]}
    percepts: [speed, gap_ahead, closing_speed]
agent:
  algorithm: icarus
  alpha: 0.5                      # other hyperparameters: Icarus' defaults (icarus/config.py)
  model: counts                   # the leader's IDM reactions make outcomes vary within a bin
  discretizer:
    speed: {low: -1.25, high: 121.25, bins: 49}
    gap_ahead: [0, 25, 50, 75, 100, 150, 200, 350, 499.9, 501]
    closing_speed: [-100, -10, -2.5, 2.5, 10, 100]
budget:
  timesteps: 20000                # ~156 laps; early laps end in collisions while it learns to follow
seed: 0
output:
  folder: "runs/{name}-{seed}"
  checkpoint_interval: 2000
