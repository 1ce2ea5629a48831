# Why is re-acceleration after a reset slow (about 5-9 ft/s^2, the paper says ~15)? Each
# row moves one choice the paper leaves open, from configs/reproduce.yaml over configs/accel.yaml.
#   icarus reproduce --ablation configs/ablations/reacceleration.yaml
# trains every row whose folder (runs/ablations/<row>) has no runs yet, 30 runs per condition,
# re-measures the others, and writes runs/ablations/reacceleration/table.md (committed:
# results/ablations/); the defaults row re-measures runs/reproduce/100 (`icarus reproduce --runs 100`).
# There is no epsilon *schedule* in the agent (icarus.config: epsilon is one constant, the paper's
# 10%); the rows vary the constant.
runs: 30
rows:
  gamma-0.8: [agent.gamma=0.8]              # default 0.95 (Sutton & Barto)
  gamma-0.99: [agent.gamma=0.99]
  alpha-0.1: [agent.alpha=0.1]              # configs/accel.yaml: 0.5; Icarus' default 0.1
  alpha-1: [agent.alpha=1.0]                # deterministic task: the last outcome is the answer
  epsilon-0.05: [agent.epsilon=0.05]        # the paper: 0.1
  epsilon-0.2: [agent.epsilon=0.2]
  planning-1: [agent.planning_limit=1]      # default 10 prioritized sweeps a step (0 learns nothing)
  planning-100: [agent.planning_limit=100]
  q-learning: [agent.planning=none]         # one-step Q-learning, no model
  decision-1s: [env.config.policy_frequency=1]      # default 2 Hz (0.5 s)
  decision-0.2s: [env.config.policy_frequency=5]
  penalty-1: [env.config.speed_limit_reward=-1]     # default -2 per s above the limit
  penalty-5: [env.config.speed_limit_reward=-5]
  coarse-bins: ["agent.discretizer.speed=[0, 10, 20, 30, 40, 50, 58.75, 63.75, 66, 71.25, 80, 100, 121]"]
  coarse-bins-penalty-1: ["agent.discretizer.speed=[0, 10, 20, 30, 40, 50, 58.75, 63.75, 66, 71.25, 80, 100, 121]",
                          env.config.speed_limit_reward=-1]
