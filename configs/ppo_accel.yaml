# PPO (stable-baselines3) on the acceleration task: the comparison's second SB3 family.
# Agent keys are SB3's PPO keywords; every one left out takes the default of baselines/ppo_config.py
# (highway-env's published PPO settings for highway-fast-v0 except gamma 0.99, with the reason).
#   icarus train configs/ppo_accel.yaml
name: ppo_accel
env:
  id: pharos-accel-v0
  config: {}
agent:
  algorithm: ppo
budget: {timesteps: 20000}
seed: 0
evaluation: {interval: 2000, episodes: 1}
output: {folder: "runs/{name}-{seed}", checkpoint_interval: 5000, plot: true}
