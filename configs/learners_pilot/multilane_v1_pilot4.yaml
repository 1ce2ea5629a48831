# Fourth pilot on pharos-multilane-v1 (3 seeds, compare_multilane_v1's budget and schedule): the
# stack with the learner fixes on both modules (initial Q -1, tried actions first, counts model) and
# a smaller lane-change table: the four side gaps only (144 states instead of 3,024 with gap_ahead and
# lane_index; the module applies below 200 ft of gap ahead anyway, and a missing lane reads 0), also
# with epsilon 0.2 in that module.
#   nice -n 10 python -m lab.cli compare configs/learners_pilot/multilane_v1_pilot4.yaml --out runs/learners_pilot/multilane_v1_p4
name: multilane_v1_pilot4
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
  fixes_side_gaps:
    experiment: ../multilane_subsumption.yaml
    set: [agent.layers.0.learner.initial_q=-1.0, agent.layers.0.learner.untried_actions=avoid,
          agent.layers.0.learner.model=counts, agent.layers.1.learner.initial_q=-1.0,
          agent.layers.1.learner.untried_actions=avoid, agent.layers.1.learner.model=counts,
          "agent.layers.0.percepts=[gap_ahead_left, gap_behind_left, gap_ahead_right, gap_behind_right]"]
  fixes_side_gaps_epsilon_02:
    experiment: ../multilane_subsumption.yaml
    set: [agent.layers.0.learner.initial_q=-1.0, agent.layers.0.learner.untried_actions=avoid,
          agent.layers.0.learner.model=counts, agent.layers.1.learner.initial_q=-1.0,
          agent.layers.1.learner.untried_actions=avoid, agent.layers.1.learner.model=counts,
          "agent.layers.0.percepts=[gap_ahead_left, gap_behind_left, gap_ahead_right, gap_behind_right]", agent.layers.0.learner.epsilon=0.2]
  rule_based:
    experiment: ../rule_based_multilane.yaml
