# The first settling definition (too lenient: see docs/results/reproduction.md), kept for comparison: a 5 ft/s band,
# nothing asked of the run after its 1000 ft stretch. Otherwise configs/reproduce.yaml.
#   icarus reproduce --config configs/reproduce_lenient.yaml --reanalyse runs/reproduce/100 --runs 100 --out runs/reproduce/100-lenient
# (after `icarus reproduce --runs 100`; committed: results/reproduce/100-lenient/)
experiment: accel.yaml
overrides: []                     # e.g. [env.config.speed_limit_reward=-1]: a variant of the base
runs: 12                          # paper, section 4: "In a total of 12 runs"
first_seed: 0
conditions:                       # the first is the baseline of the reduction
  without bias: [agent.bias_from_past_experience=false]
  with bias: [agent.bias_from_past_experience=true]
settling:                         # lab/measure/settling.py: the definition and why these defaults
  band_ftps: 5.0
  min_stretch_ft: 1000.0
  max_excursion_steps: 3
  max_overshoot_ftps: null
  max_departure_ft: null
  max_mean_offset_ftps: null
plots_per_condition: 3
workers: 2
