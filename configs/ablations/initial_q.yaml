# Where Q-values start (agent.initial_q; the paper's Figure 1, step 1: 0, the default), 100 runs per
# condition, each row measured under the strict default settling definition and the lenient first
# one (configs/reproduce_lenient.yaml's), from configs/reproduce.yaml over configs/accel.yaml:
#   icarus reproduce --ablation configs/ablations/initial_q.yaml
# trains every row whose folder (results/ablations/<row>) has no runs yet, re-measures the others,
# writes the lenient analysis to results/ablations/<row>-lenient and the table to
# results/ablations/initial-q/table.md; the defaults row (initial_q = 0) is results/reproduce/100,
# re-measured in place, and results/reproduce/100-lenient.
# The values lie between the smallest and largest discounted return a step can bring on
# pharos-accel-v0 with gamma 0.95 (docs/reproduction.md, "Where Q-values start"): a step's reward is at
# least -1 (braking at a standstill, filtered, no progress; a crash ends the episode at >= -11) and at
# most 0.33 (0.01 per ft at the 66 ft/s limit for 0.5 s), so every return lies in
# [-1 / (1 - 0.95), 0.33 / (1 - 0.95)] = [-20, 6.6].
runs: 100
table: initial-q
definitions:
  strict: {}                      # configs/reproduce.yaml's, the default
  lenient:                        # configs/reproduce_lenient.yaml's, the first definition
    band_ftps: 5.0
    max_overshoot_ftps: null
    max_departure_ft: null
    max_mean_offset_ftps: null
rows:
  initial-q--10: [agent.initial_q=-10]     # half the smallest return: pessimistic
  initial-q-3.3: [agent.initial_q=3.3]     # half the largest
  initial-q-5: [agent.initial_q=5]         # three quarters of the largest
  initial-q-6.6: [agent.initial_q=6.6]     # the largest: optimistic about every untried pair
