# Icarus on the paper's acceleration task (sections 3 and 4): 3500 ft, one lane, 66 ft/s limit,
# the 7 accelerations, reset to the start at 0 ft/s after each lap.
#   icarus train configs/accel.yaml
# Every key left out takes its default: icarus/config.py gives each agent default with its source
# (gamma 0.95 and alpha 0.1 from Sutton & Barto, epsilon 0.1 from the paper, section 3, prioritized
# sweeping from the paper's Figure 1, ...), docs/environment.md the env's.
name: accel
env:
  id: pharos-accel-v0
  config: {}
agent:
  algorithm: icarus
  alpha: 0.5                      # deterministic task (one lane, no leader in range): big steps are safe
  discretizer:                    # paper, section 3: speed and distance to the next car, discretised
    # Speeds from rest are multiples of 2.5 ft/s (5 ft/s^2 for 0.5 s): one bin per reachable speed,
    # centred on it, so that "each new speed corresponds to a new state" (paper, section 4) and
    # 65 ft/s (the best below the 66 ft/s limit) and 67.5 ft/s are different states.
    speed: {low: -1.25, high: 121.25, bins: 49}
    gap_ahead: [0, 25, 50, 100, 200, 350, 499.9, 501]   # 500 = nothing within sensor range
budget:
  laps: 8                         # 28,000 ft: several laps past the paper's settling distances
seed: 0
output:
  folder: "runs/{name}-{seed}"     # runs/accel-0 for seed 0
  checkpoint_interval: 500
