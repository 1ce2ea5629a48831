# The street comparison: on held-out generated streets of the intersections preset (3-4 signalised
# intersections with cross traffic, light traffic queueing at red; every reset draws a new street and
# traffic from its seed, training and evaluation seeds disjoint, lab/run/seeding.py), the street
# subsumption stack (stop-line module above the acceleration module), monolithic Icarus over the
# union of its percepts, DQN and the rule-based expert, the reference for good driving: a lap within
# 5% of the expert's time on the same street, completed with no collision and no violation.
#   nice -n 5 icarus compare configs/compare_street.yaml   # -> runs/compare_street (committed: results/compare_street)
name: compare_street
env:
  id: pharos-street-v0
  config: {road: {preset: intersections}}
budget_timesteps: 30000
seeds: 10                         # as the v1 comparisons; about 25 minutes of one core
first_seed: 0
evaluation_interval: 1000         # 3 held-out streets every 1,000 steps: the learning curves
evaluation_episodes: 3
final_episodes: 20                # held-out streets per run for the table (and as many training streets: the gap); the least the lab allows on varied traffic
reference: rule_based
tolerance: 0.05
workers: 1
# steps to good driving: the first method's mean over the second's (a run that never gets there counts at the budget)
ratios:
  - [dqn, icarus_monolithic]
methods:
  subsumption:
    experiment: street_subsumption_intersections.yaml
  icarus_monolithic:
    experiment: icarus_street.yaml
  dqn:
    experiment: dqn_street.yaml
  rule_based:
    experiment: rule_based_street.yaml
