# The subsumption comparison on pharos-multilane-v1: seeded random traffic (light preset, about 12 zombies
# at 35..60 ft/s on 3 lanes, drawn on every reset) instead of v0's one fixed lap. The subsumption
# stack (both applicability choices), monolithic Icarus on the 21 joint commands, DQN and the
# rule-based driver (the reference for good driving, judged per lap on the same held-out lap).
# Training laps and evaluation laps come from disjoint seed streams (lab/run/seeding.py).
# The tuned Icarus and DQN run beside the defaults: each tuned by an Optuna study of 8 trials
# at this budget (configs/tune_*_multilane_v1.yaml, results/tune/*_multilane_v1/), on seeds 1000.. and
# laps these runs never see.
#   icarus compare configs/compare_multilane_v1.yaml   # -> runs/compare_multilane_v1 (committed: results/compare_multilane_v1)
name: compare_multilane_v1
env:
  id: pharos-multilane-v1
  config: {}
budget_timesteps: 10000           # v0's stacks reached good driving within ~4,100 [3,100, 5,200] steps
seeds: 10
first_seed: 0
evaluation_interval: 1000         # 3 evaluation laps every 1,000 steps: the learning curves
evaluation_episodes: 3            # a round is good when each of its 3 laps is good
final_episodes: 20                # held-out laps per run for the table (and as many training laps: the gap)
reference: rule_based
tolerance: 0.05
workers: 2
# steps to good driving: the first method's mean over the second's (a run that never gets there counts at the budget)
ratios:
  - [dqn, icarus_monolithic]
  - [dqn, icarus_tuned]
  - [dqn_tuned, icarus_monolithic]
  - [dqn_tuned, icarus_tuned]
methods:                          # the slow DQN runs first: they start first on the 2 workers
  dqn:
    experiment: dqn_multilane.yaml
  dqn_tuned:
    experiment: tuned/dqn_multilane_v1.yaml
  subsumption_close_ahead:
    experiment: multilane_subsumption.yaml
  subsumption_always:
    experiment: multilane_subsumption_always.yaml
  icarus_monolithic:
    experiment: icarus_multilane.yaml
  icarus_tuned:
    experiment: tuned/icarus_multilane_v1.yaml
  rule_based:
    experiment: rule_based_multilane.yaml
