# Active perception on the street: passive vs active perception on pharos-street-v0's generated streets
# (intersections preset: 3-4 signalised intersections with cross traffic, light traffic queueing at
# red; every reset draws a new street and traffic from its seed, training and evaluation seeds
# disjoint, lab/run/seeding.py). Passive Icarus reads every street percept at every decision
# (configs/icarus_street.yaml, on pharos-street-v0); active Icarus drives pharos-street-active-v0 (the
# same streets, traffic, rules and dynamics; requests of ahead_own_lane and next_light as actions, up to
# 3 per decision at -0.01 each) with Lion-style suppression of inconsistent internal states and without
# it. The budget counts every env step, requests included (compare_street's 30,000). The rule-based
# expert is the reference for good driving: a lap within 5% of its time on the same street, with no
# collision and no violation.
#   nice -n 10 icarus compare configs/compare_active_perception_street.yaml --out runs/active_perception_street --workers 1
# then: nice -n 10 python -m lab.experiments.active_perception.report runs/active_perception_street --laps 5
# (committed tables and summaries, no run folders: results/active_perception_street/)
name: compare_active_perception_street
env:
  id: pharos-street-v0
  config: {road: {preset: intersections}}
budget_timesteps: 30000
seeds: 10                         # 10 x 30,000 steps x 4 methods (about 25 minutes of one core)
first_seed: 0
evaluation_interval: 1000         # 3 held-out streets every 1,000 steps: the learning curves
evaluation_episodes: 3
final_episodes: 20                # held-out streets per run for the table; the least the lab allows on varied traffic
reference: rule_based
tolerance: 0.05
workers: 1
methods:
  icarus_passive:
    experiment: icarus_street.yaml
  icarus_active_suppress:
    experiment: active_perception_street.yaml
    env: {id: pharos-street-active-v0, config: {road: {preset: intersections}}}
  icarus_active_no_suppression:
    experiment: active_perception_street.yaml
    set: ["agent.aliasing=none"]
    env: {id: pharos-street-active-v0, config: {road: {preset: intersections}}}
  rule_based:
    experiment: rule_based_street.yaml
