# Ninth pilot on pharos-multilane-v1 (3 seeds, compare_multilane_v1's budget and schedule): the
# eighth pilot's accel_q10 stack (optimistic acceleration module) with initial Q 20 there instead, or
# with an optimistic lane-change module too (initial Q 0: above its returns, which are below 0);
# accel_q10 again as the control.
#   nice -n 10 python -m lab.cli compare configs/learners_pilot/multilane_v1_pilot9.yaml --out runs/learners_pilot/multilane_v1_p9
name: multilane_v1_pilot9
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
  accel_q10:
    experiment: ../multilane_subsumption.yaml
    set: [agent.layers.0.learner.initial_q=-1.0, agent.layers.0.learner.untried_actions=avoid,
          agent.layers.0.learner.model=counts, agent.layers.1.learner.initial_q=10.0,
          agent.layers.1.learner.untried_actions=avoid, agent.layers.1.learner.model=counts,
          agent.layers.0.terminal_on_exit=true,
          "agent.layers.0.percepts=[gap_ahead_left, gap_behind_left, gap_ahead_right, gap_behind_right]",
          "agent.discretizer.speed={low: -1.25, high: 121.25, bins: 49}"]
  accel_q20:
    experiment: ../multilane_subsumption.yaml
    set: [agent.layers.0.learner.initial_q=-1.0, agent.layers.0.learner.untried_actions=avoid,
          agent.layers.0.learner.model=counts, agent.layers.1.learner.initial_q=10.0,
          agent.layers.1.learner.untried_actions=avoid, agent.layers.1.learner.model=counts,
          agent.layers.0.terminal_on_exit=true,
          "agent.layers.0.percepts=[gap_ahead_left, gap_behind_left, gap_ahead_right, gap_behind_right]",
          "agent.discretizer.speed={low: -1.25, high: 121.25, bins: 49}",
          agent.layers.1.learner.initial_q=20.0]
  accel_q10_lc_q0:
    experiment: ../multilane_subsumption.yaml
    set: [agent.layers.0.learner.initial_q=-1.0, agent.layers.0.learner.untried_actions=avoid,
          agent.layers.0.learner.model=counts, agent.layers.1.learner.initial_q=10.0,
          agent.layers.1.learner.untried_actions=avoid, agent.layers.1.learner.model=counts,
          agent.layers.0.terminal_on_exit=true,
          "agent.layers.0.percepts=[gap_ahead_left, gap_behind_left, gap_ahead_right, gap_behind_right]",
          "agent.discretizer.speed={low: -1.25, high: 121.25, bins: 49}",
          agent.layers.0.learner.initial_q=0.0]
  rule_based:
    experiment: ../rule_based_multilane.yaml
