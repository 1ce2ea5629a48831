# Seventh pilot on pharos-multilane-v1 (3 seeds, compare_multilane_v1's budget and schedule): the
# sixth pilot's fine_speed stack (a) with the lane-change module's initial Q at 0 (an untried lane
# change beats a costly keep, and the 144-state table is explored greedily), (b) with a car-following
# module on closing speed (multilane_stack_v1_follow.yaml), (c) both.
#   nice -n 10 python -m lab.cli compare configs/learners_pilot/multilane_v1_pilot7.yaml --out runs/learners_pilot/multilane_v1_p7
name: multilane_v1_pilot7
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
  fine_speed_lc_q0:
    experiment: ../multilane_subsumption.yaml
    set: [agent.layers.0.learner.initial_q=-1.0, agent.layers.0.learner.untried_actions=avoid,
          agent.layers.0.learner.model=counts, agent.layers.1.learner.initial_q=-1.0,
          agent.layers.1.learner.untried_actions=avoid, agent.layers.1.learner.model=counts,
          agent.layers.0.terminal_on_exit=true,
          "agent.layers.0.percepts=[gap_ahead_left, gap_behind_left, gap_ahead_right, gap_behind_right]",
          "agent.discretizer.speed={low: -1.25, high: 121.25, bins: 49}",
          agent.layers.0.learner.initial_q=0.0]
  follow:
    experiment: multilane_stack_v1_follow.yaml
    env: &closing_env
      id: pharos-multilane-v1
      config:
        percepts: [speed, gap_ahead, lane_index, gap_ahead_left, gap_behind_left, gap_ahead_right,
                   gap_behind_right, lane_change_active, closing_speed]
  follow_lc_q0:
    experiment: multilane_stack_v1_follow.yaml
    env: *closing_env
    set: [agent.layers.0.learner.initial_q=0.0]
  rule_based:
    experiment: ../rule_based_multilane.yaml
