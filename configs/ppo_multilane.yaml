# configs/ppo_accel.yaml on the multi-lane task (21 joint commands), with dqn_multilane.yaml's budget.
#   icarus train configs/ppo_multilane.yaml
base: ppo_accel.yaml
name: ppo_multilane
env:
  id: pharos-multilane-v0
budget: {timesteps: 50000}
