# Active perception on the street (paper section 5 after Whitehead and Ballard 1991): Icarus
# that learns where to look as well as how to drive, on pharos-street-v0's generated streets
# (intersections preset: 3-4 signalised intersections with cross traffic, light traffic queueing at
# red) with perceptual requests as actions (pharos-street-active-v0: 7 accelerations + the sensors
# ahead_own_lane and next_light, up to 3 requests per decision at -0.01 each). Lion-style suppression
# of inconsistent internal states is on (agent.aliasing: none turns it off). The bins are the passive
# street table's (configs/icarus_street.yaml) with a first "none" bin per sensor percept: the env's default.
#   nice -n 5 python -m lab.cli train configs/active_perception_street.yaml
name: active_perception_street
env:
  id: pharos-street-active-v0
  config: {road: {preset: intersections}}
agent:
  algorithm: active_icarus
  alpha: 0.5                      # as configs/icarus_street.yaml; the rest: defaults
  aliasing: suppress
budget: {timesteps: 30000}
seed: 0
evaluation: {interval: 1000, episodes: 1}
output: {folder: "runs/{name}-{seed}", checkpoint_interval: 5000, plot: true}
