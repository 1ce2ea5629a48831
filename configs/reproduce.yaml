# The paper's section 4 experiment: Icarus without and with bias from past experience,
# the same seeds and budget (configs/accel.yaml's), settling distance per run.
#   icarus reproduce [--runs N] [--out DIR]   # -> runs/reproduce/N (12 by default); run again to resume
experiment: accel.yaml
overrides: []                     # e.g. [env.config.speed_limit_reward=-1]: a variant of the base
runs: 12                          # paper, section 4: "In a total of 12 runs"
first_seed: 0
conditions:                       # the first is the baseline of the reduction
  without bias: [agent.bias_from_past_experience=false]
  with bias: [agent.bias_from_past_experience=true]
settling:                         # lab/measure/settling.py: the definition and why these defaults
  band_ftps: 2.5                  # 62.5-67.5 ft/s about v* = 65: steady cruising at 60 is not settled
  min_stretch_ft: 1000.0
  max_excursion_steps: 3
  max_overshoot_ftps: 20.0        # never above 85 ft/s afterwards (null: off)
  max_departure_ft: 1000.0        # never out of band for more than 1000 ft afterwards (null: off)
  max_mean_offset_ftps: 2.5       # the stretch's mean speed within 2.5 ft/s of v* (null: off)
plots_per_condition: 3
workers: 2
