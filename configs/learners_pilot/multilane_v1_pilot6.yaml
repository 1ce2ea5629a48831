# Sixth pilot on pharos-multilane-v1 (3 seeds, compare_multilane_v1's budget and schedule): the
# fifth pilot's best (learner fixes, lane-change module on the four side gaps with terminal_on_exit)
# with configs/accel.yaml's speed bins (one per reachable speed, 49) in the acceleration module instead
# of the multi-lane configs' 12 (sized for the monolithic table, which the stack does not have); and
# the same with finer gap bins below 100 ft (lane change reads gap_ahead no more, so only the
# acceleration module sees them).
#   nice -n 10 python -m lab.cli compare configs/learners_pilot/multilane_v1_pilot6.yaml --out runs/learners_pilot/multilane_v1_p6
name: multilane_v1_pilot6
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
  fine_speed:
    experiment: ../multilane_subsumption.yaml
    set: [agent.layers.0.learner.initial_q=-1.0, agent.layers.0.learner.untried_actions=avoid,
          agent.layers.0.learner.model=counts, agent.layers.1.learner.initial_q=-1.0,
          agent.layers.1.learner.untried_actions=avoid, agent.layers.1.learner.model=counts,
          agent.layers.0.terminal_on_exit=true,
          "agent.layers.0.percepts=[gap_ahead_left, gap_behind_left, gap_ahead_right, gap_behind_right]",
          "agent.discretizer.speed={low: -1.25, high: 121.25, bins: 49}"]
  fine_speed_fine_gaps:
    experiment: ../multilane_subsumption.yaml
    set: [agent.layers.0.learner.initial_q=-1.0, agent.layers.0.learner.untried_actions=avoid,
          agent.layers.0.learner.model=counts, agent.layers.1.learner.initial_q=-1.0,
          agent.layers.1.learner.untried_actions=avoid, agent.layers.1.learner.model=counts,
          agent.layers.0.terminal_on_exit=true,
          "agent.layers.0.percepts=[gap_ahead_left, gap_behind_left, gap_ahead_right, gap_behind_right]",
          "agent.discretizer.speed={low: -1.25, high: 121.25, bins: 49}",
          "agent.discretizer.gap_ahead=[0, 10, 20, 30, 40, 50, 75, 100, 150, 200, 350, 499.9, 501]"]
  rule_based:
    experiment: ../rule_based_multilane.yaml
