# Eighth pilot on pharos-multilane-v1 (3 seeds, compare_multilane_v1's budget and schedule): the
# sixth pilot's fine_speed stack with an optimistic acceleration module: initial Q 7 (just above the
# best return, 0.315 a step / (1 - 0.95) = 6.3) or 10, so every command of a visited state is tried
# (with the counts model, optimism under uncertainty) instead of the first that pays being kept.
#   nice -n 10 python -m lab.cli compare configs/learners_pilot/multilane_v1_pilot8.yaml --out runs/learners_pilot/multilane_v1_p8
name: multilane_v1_pilot8
env:
  id: pharos-multilane-v1
  config: {}
budget_timesteps: 10000
seeds: 3
first_seed: 0
evaluation_interval: 1000
evaluation_episodes: 3
final_episodes: 20
reference: rule_based
tolerance: 0.05
workers: 1
methods:
  accel_q7:
    experiment: ../multilane_subsumption.yaml
    set: [agent.layers.0.learner.initial_q=-1.0, agent.layers.0.learner.untried_actions=avoid,
          agent.layers.0.learner.model=counts, agent.layers.1.learner.initial_q=-1.0,
          agent.layers.1.learner.untried_actions=avoid, agent.layers.1.learner.model=counts,
          agent.layers.0.terminal_on_exit=true,
          "agent.layers.0.percepts=[gap_ahead_left, gap_behind_left, gap_ahead_right, gap_behind_right]",
          "agent.discretizer.speed={low: -1.25, high: 121.25, bins: 49}",
          agent.layers.1.learner.initial_q=7.0]
  accel_q10:
    experiment: ../multilane_subsumption.yaml
    set: [agent.layers.0.learner.initial_q=-1.0, agent.layers.0.learner.untried_actions=avoid,
          agent.layers.0.learner.model=counts, agent.layers.1.learner.initial_q=-1.0,
          agent.layers.1.learner.untried_actions=avoid, agent.layers.1.learner.model=counts,
          agent.layers.0.terminal_on_exit=true,
          "agent.layers.0.percepts=[gap_ahead_left, gap_behind_left, gap_ahead_right, gap_behind_right]",
          "agent.discretizer.speed={low: -1.25, high: 121.25, bins: 49}",
          agent.layers.1.learner.initial_q=10.0]
  rule_based:
    experiment: ../rule_based_multilane.yaml
