# Second pilot on pharos-accel-v1 (3 seeds, compare_accel_v1's budget and schedule): the learner
# fixes (initial_q -1, untried_actions avoid, the counts model) with finer gap bins below 100 ft,
# and closing speed as a percept on a smaller table (12 speed bins, as the multi-lane configs).
#   nice -n 10 python -m lab.cli compare configs/learners_pilot/accel_v1_pilot2.yaml --out runs/learners_pilot/accel_v1_p2
name: accel_v1_pilot2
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
  q_counts:
    experiment: ../accel.yaml
    set: [agent.initial_q=-1.0, agent.untried_actions=avoid, agent.model=counts]
  fine_gaps:
    experiment: ../accel.yaml
    set: ["agent.discretizer.gap_ahead=[0, 10, 20, 30, 40, 50, 75, 100, 150, 200, 350, 499.9, 501]"]
  q_counts_fine_gaps:
    experiment: ../accel.yaml
    set: ["agent.discretizer.gap_ahead=[0, 10, 20, 30, 40, 50, 75, 100, 150, 200, 350, 499.9, 501]",
          agent.initial_q=-1.0, agent.untried_actions=avoid, agent.model=counts]
  closing_small_table:
    experiment: ../accel.yaml
    env: {id: pharos-accel-v1, config: {percepts: [speed, gap_ahead, closing_speed]}}
    set: ["agent.discretizer.speed=[0, 10, 20, 30, 40, 50, 58.75, 63.75, 66, 71.25, 80, 100, 121]",
          "agent.discretizer.gap_ahead=[0, 10, 20, 30, 50, 100, 200, 350, 499.9, 501]",
          "agent.discretizer.closing_speed=[-100, -10, -2.5, 2.5, 5, 10, 20, 100]",
          agent.initial_q=-1.0, agent.untried_actions=avoid, agent.model=counts]
  rule_based:
    experiment: ../rule_based_accel.yaml
