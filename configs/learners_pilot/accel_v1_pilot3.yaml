# Third pilot on pharos-accel-v1 (3 seeds, compare_accel_v1's budget and schedule): the learner
# fixes with an optimistic initial Q (10, above the best return 0.315 / (1 - 0.95) = 6.3: every
# command of a visited state gets tried) instead of -1, on the paper's two percepts and with closing
# speed on the smaller table.
#   nice -n 10 python -m lab.cli compare configs/learners_pilot/accel_v1_pilot3.yaml --out runs/learners_pilot/accel_v1_p3
name: accel_v1_pilot3
env:
  id: pharos-accel-v1
  config: {}
budget_timesteps: 20000
seeds: 3
first_seed: 0
evaluation_interval: 2000
evaluation_episodes: 3
final_episodes: 20
reference: rule_based
tolerance: 0.05
workers: 1
methods:
  q10_counts:
    experiment: ../accel.yaml
    set: [agent.initial_q=10.0, agent.untried_actions=avoid, agent.model=counts]
  closing_q10:
    experiment: ../accel.yaml
    env: {id: pharos-accel-v1, config: {percepts: [speed, gap_ahead, closing_speed]}}
    set: ["agent.discretizer.speed=[0, 10, 20, 30, 40, 50, 58.75, 63.75, 66, 71.25, 80, 100, 121]",
          "agent.discretizer.gap_ahead=[0, 10, 20, 30, 50, 100, 200, 350, 499.9, 501]",
          "agent.discretizer.closing_speed=[-100, -10, -2.5, 2.5, 5, 10, 20, 100]",
          agent.initial_q=10.0, agent.untried_actions=avoid, agent.model=counts]
  rule_based:
    experiment: ../rule_based_accel.yaml
