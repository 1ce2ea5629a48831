# configs/dqn_accel.yaml on pharos-street-v1 (intersections preset: signals and two-way stops with
# cross vehicles), over the env's full v1 observation.
#   icarus train configs/dqn_street_v1.yaml
base: dqn_accel.yaml
name: dqn_street_v1
env:
  id: pharos-street-v1
  config: {road: {preset: intersections}}
budget: {timesteps: 30000}
