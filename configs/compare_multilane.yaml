# The subsumption comparison: the stack (both applicability choices for the lane-change
# module) against monolithic Icarus on the 21 joint commands (same bins over the union of the
# stack's percepts), DQN on the 21 commands and the rule-based driver (IDM + MOBIL, the reference
# for "good driving"). Same env, seeds and budget for all, measured by lab/experiments/comparison.py.
#   icarus compare configs/compare_multilane.yaml        # -> runs/compare_multilane (committed: results/compare_multilane)
#   icarus compare configs/compare_multilane.yaml --seeds 4 --budget 20000 --out runs/compare_multilane-quick
name: compare_multilane
env:
  id: pharos-multilane-v0
  config: {}                      # default slow traffic: 6 zombies at 40/50 ft/s on 3 lanes
budget_timesteps: 30000           # the stacks settle within ~10,000 steps; DQN gets the same
seeds: 10
first_seed: 0
evaluation_interval: 1000         # greedy lap every 1,000 steps: the learning curves
evaluation_episodes: 1            # the env has no jitter: every evaluation lap is the same lap
final_episodes: 3
reference: rule_based
tolerance: 0.05
workers: 2
# steps to good driving: the first method's mean over the second's (a run that never gets there counts at the budget)
ratios:
  - [dqn, icarus_monolithic]
methods:
  subsumption_close_ahead:
    experiment: multilane_subsumption.yaml
  subsumption_always:
    experiment: multilane_subsumption_always.yaml
  icarus_monolithic:
    experiment: icarus_multilane.yaml
  dqn:
    experiment: dqn_multilane.yaml
  rule_based:
    experiment: rule_based_multilane.yaml
