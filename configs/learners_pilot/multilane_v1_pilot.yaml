# Pilot on pharos-multilane-v1 (3 seeds, compare_multilane_v1's budget and schedule): the committed
# stack (close ahead) against candidate learner settings and percepts.
#   nice -n 10 python -m lab.cli compare configs/learners_pilot/multilane_v1_pilot.yaml --out runs/learners_pilot/multilane_v1_p1
name: multilane_v1_pilot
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
  subsumption_close_ahead:
    experiment: ../multilane_subsumption.yaml
  stack_fixes:                    # the committed stack, the learner fixes on both modules
    experiment: ../multilane_subsumption.yaml
    set: [agent.layers.0.learner.initial_q=-1.0, agent.layers.0.learner.untried_actions=avoid,
          agent.layers.0.learner.model=counts, agent.layers.1.learner.initial_q=-1.0,
          agent.layers.1.learner.untried_actions=avoid, agent.layers.1.learner.model=counts]
  stack_closing:
    experiment: multilane_stack_closing.yaml
    env: &closing_env
      id: pharos-multilane-v1
      config:
        percepts: [speed, gap_ahead, lane_index, gap_ahead_left, gap_behind_left, gap_ahead_right,
                   gap_behind_right, lane_change_active, closing_speed]
  stack_follow:
    experiment: multilane_stack_follow.yaml
    env: *closing_env
  rule_based:
    experiment: ../rule_based_multilane.yaml
