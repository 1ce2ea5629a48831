# Pilot on pharos-accel-v1 (3 seeds, compare_accel_v1's budget and schedule): the committed Icarus
# method against candidate learner settings.
#   nice -n 10 python -m lab.cli compare configs/learners_pilot/accel_v1_pilot.yaml --out runs/learners_pilot/accel_v1_p1
name: accel_v1_pilot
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
  icarus:
    experiment: ../accel.yaml
  q_counts:                       # the learner fixes alone, the paper's two percepts
    experiment: ../accel.yaml
    set: [agent.initial_q=-1.0, agent.untried_actions=avoid, agent.model=counts]
  closing:                        # closing speed as a third percept, the paper's learner
    experiment: ../accel.yaml
    env: {id: pharos-accel-v1, config: {percepts: [speed, gap_ahead, closing_speed]}}
    set: ["agent.discretizer.closing_speed=[-100, -10, -2.5, 2.5, 5, 10, 20, 100]"]
  closing_q_counts:               # both
    experiment: ../accel.yaml
    env: {id: pharos-accel-v1, config: {percepts: [speed, gap_ahead, closing_speed]}}
    set: ["agent.discretizer.closing_speed=[-100, -10, -2.5, 2.5, 5, 10, 20, 100]",
          agent.initial_q=-1.0, agent.untried_actions=avoid, agent.model=counts]
  rule_based:
    experiment: ../rule_based_accel.yaml
