# Third pilot on pharos-multilane-v1 (3 seeds, compare_multilane_v1's budget and schedule): the
# stack with the learner fixes on both modules (initial Q -1, tried actions first, counts model),
# and more lane-change exploration: epsilon 0.2 in the lane-change module, 50 planning updates a
# step in both, or the lane-change module's initial Q at 0 (untried lane changes beat a costly keep).
#   nice -n 10 python -m lab.cli compare configs/learners_pilot/multilane_v1_pilot3.yaml --out runs/learners_pilot/multilane_v1_p3
name: multilane_v1_pilot3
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
  fixes_lc_epsilon_02:
    experiment: ../multilane_subsumption.yaml
    set: [agent.layers.0.learner.initial_q=-1.0, agent.layers.0.learner.untried_actions=avoid,
          agent.layers.0.learner.model=counts, agent.layers.1.learner.initial_q=-1.0,
          agent.layers.1.learner.untried_actions=avoid, agent.layers.1.learner.model=counts,
          agent.layers.0.learner.epsilon=0.2]
  fixes_planning_50:
    experiment: ../multilane_subsumption.yaml
    set: [agent.layers.0.learner.initial_q=-1.0, agent.layers.0.learner.untried_actions=avoid,
          agent.layers.0.learner.model=counts, agent.layers.1.learner.initial_q=-1.0,
          agent.layers.1.learner.untried_actions=avoid, agent.layers.1.learner.model=counts,
          agent.layers.0.learner.planning_limit=50, agent.layers.1.learner.planning_limit=50]
  fixes_lc_initial_q_0:
    experiment: ../multilane_subsumption.yaml
    set: [agent.layers.0.learner.initial_q=-1.0, agent.layers.0.learner.untried_actions=avoid,
          agent.layers.0.learner.model=counts, agent.layers.1.learner.initial_q=-1.0,
          agent.layers.1.learner.untried_actions=avoid, agent.layers.1.learner.model=counts,
          agent.layers.0.learner.initial_q=0.0]
  rule_based:
    experiment: ../rule_based_multilane.yaml
