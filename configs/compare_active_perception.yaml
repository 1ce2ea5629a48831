# Active perception: passive vs active perception on pharos-multilane-v1's traffic (seeded random traffic, light
# preset). Passive Icarus reads every percept at every decision (configs/icarus_multilane.yaml, on
# pharos-multilane-v1); active Icarus drives pharos-multilane-active-v0 (the same road, traffic, laps
# and dynamics; requests as actions, up to 3 per decision at -0.01 each) with Lion-style suppression
# of inconsistent internal states and without it. The budget counts every env step, requests included.
# The rule-based driver on pharos-multilane-v1 is the reference for good driving (lap by lap).
#   nice -n 5 icarus compare configs/compare_active_perception.yaml --out runs/active_perception --workers 1
# then: nice -n 5 python -m lab.experiments.active_perception.report runs/active_perception --laps 5 --stack-budget 20000
# (committed tables and summaries, no run folders: results/active_perception/)
name: compare_active_perception
env:
  id: pharos-multilane-v1
  config: {}
budget_timesteps: 20000          # sized to ~20 min of one core (one seed of all four at 10,000 steps: 54 s wall)
seeds: 10
first_seed: 0
evaluation_interval: 1000
evaluation_episodes: 3
final_episodes: 20
reference: rule_based
tolerance: 0.05
workers: 1
methods:
  icarus_passive:
    experiment: icarus_multilane.yaml
  icarus_active_suppress:
    experiment: active_perception.yaml
    env: {id: pharos-multilane-active-v0, config: {}}
  icarus_active_no_suppression:
    experiment: active_perception.yaml
    set: ["agent.aliasing=none"]
    env: {id: pharos-multilane-active-v0, config: {}}
  rule_based:
    experiment: rule_based_multilane.yaml
