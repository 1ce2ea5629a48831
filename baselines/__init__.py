"""Baselines for the Pharos/R tasks: SB3's DQN and PPO, and the rule-based (IDM/MOBIL) expert.

``baselines.dqn``, ``baselines.ppo`` and ``baselines.rule_based`` each give a ``build`` and a
``load`` that ``lab.run.algorithms.REGISTRY`` lists, so ``icarus train`` / ``evaluate`` / ``plot`` /
``--resume`` work on their run folders unchanged. Nothing is imported here: torch loads only for
DQN and PPO. See docs/baselines.md.
"""
