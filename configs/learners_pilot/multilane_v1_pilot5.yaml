# Fifth pilot on pharos-multilane-v1 (3 seeds, compare_multilane_v1's budget and schedule): the
# stack with the learner fixes on both modules (initial Q -1, tried actions first, counts model) and
# the lane-change module's episode ending where it stops applying (terminal_on_exit: a pass that
# clears the lane ahead is worth 0 after it, not initial_q), with its percepts as committed and with
# the four side gaps only.
#   nice -n 10 python -m lab.cli compare configs/learners_pilot/multilane_v1_pilot5.yaml --out runs/learners_pilot/multilane_v1_p5
name: multilane_v1_pilot5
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
  fixes_exit:
    experiment: ../multilane_subsumption.yaml
    set: [agent.layers.0.learner.initial_q=-1.0, agent.layers.0.learner.untried_actions=avoid,
          agent.layers.0.learner.model=counts, agent.layers.1.learner.initial_q=-1.0,
          agent.layers.1.learner.untried_actions=avoid, agent.layers.1.learner.model=counts,
          agent.layers.0.terminal_on_exit=true]
  fixes_exit_side_gaps:
    experiment: ../multilane_subsumption.yaml
    set: [agent.layers.0.learner.initial_q=-1.0, agent.layers.0.learner.untried_actions=avoid,
          agent.layers.0.learner.model=counts, agent.layers.1.learner.initial_q=-1.0,
          agent.layers.1.learner.untried_actions=avoid, agent.layers.1.learner.model=counts,
          agent.layers.0.terminal_on_exit=true, "agent.layers.0.percepts=[gap_ahead_left, gap_behind_left, gap_ahead_right, gap_behind_right]"]
  rule_based:
    experiment: ../rule_based_multilane.yaml
