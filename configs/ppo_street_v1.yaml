# configs/ppo_accel.yaml on pharos-street-v1 (intersections preset), over the env's full v1 observation.
#   icarus train configs/ppo_street_v1.yaml
base: ppo_accel.yaml
name: ppo_street_v1
env:
  id: pharos-street-v1
  config: {road: {preset: intersections}}
budget: {timesteps: 30000}
