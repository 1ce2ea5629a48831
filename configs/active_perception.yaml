# Active perception (paper section 5 after Whitehead and Ballard 1991): Icarus that learns
# where to look as well as how to drive, on pharos-multilane-v1's road and traffic with perceptual
# requests as actions (pharos-multilane-active-v0: 21 commands + 5 lane sensors, up to 3 requests per
# decision at -0.01 each). Lion-style suppression of inconsistent internal states is on
# (agent.aliasing: none turns it off). The bins are the passive multi-lane table's
# (configs/icarus_multilane.yaml) with a first "none" bin per sensor percept: the env's default.
#   nice -n 5 python -m lab.cli train configs/active_perception.yaml
name: active_perception
env:
  id: pharos-multilane-active-v0
  config: {}
agent:
  algorithm: active_icarus
  alpha: 0.5                      # as configs/icarus_multilane.yaml; the rest: defaults
  aliasing: suppress
budget: {timesteps: 30000}
seed: 0
evaluation: {interval: 1000, episodes: 1}
output: {folder: "runs/{name}-{seed}", checkpoint_interval: 5000, plot: true}
