# Second pilot on pharos-multilane-v1 (3 seeds, compare_multilane_v1's budget and schedule): the
# acceleration module with the learner fixes (initial Q -1, tried actions first, counts model) and
# the lane-change module (a) with the fixes but without lane_index (a lane that does not exist reads
# gap 0 already), (b) with the paper's learner (initial Q 0, untried actions by value: they are tried
# greedily where every tried one cost), (c) both.
#   nice -n 10 python -m lab.cli compare configs/learners_pilot/multilane_v1_pilot2.yaml --out runs/learners_pilot/multilane_v1_p2
name: multilane_v1_pilot2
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
  fixes_no_lane_index:
    experiment: ../multilane_subsumption.yaml
    set: ["agent.layers.0.percepts=[gap_ahead, gap_ahead_left, gap_behind_left, gap_ahead_right, gap_behind_right]",
          agent.layers.0.learner.initial_q=-1.0, agent.layers.0.learner.untried_actions=avoid,
          agent.layers.0.learner.model=counts, agent.layers.1.learner.initial_q=-1.0,
          agent.layers.1.learner.untried_actions=avoid, agent.layers.1.learner.model=counts]
  fixes_accel_only:
    experiment: ../multilane_subsumption.yaml
    set: [agent.layers.1.learner.initial_q=-1.0, agent.layers.1.learner.untried_actions=avoid,
          agent.layers.1.learner.model=counts]
  fixes_accel_only_no_lane_index:
    experiment: ../multilane_subsumption.yaml
    set: ["agent.layers.0.percepts=[gap_ahead, gap_ahead_left, gap_behind_left, gap_ahead_right, gap_behind_right]",
          agent.layers.1.learner.initial_q=-1.0, agent.layers.1.learner.untried_actions=avoid,
          agent.layers.1.learner.model=counts]
  rule_based:
    experiment: ../rule_based_multilane.yaml
