"""Baselines for the Pharos/R tasks (issue #5): SB3's DQN and the rule-based (IDM/MOBIL) expert.

Each is an :class:`lab.run.algorithms.Algorithm` (``baselines.dqn:ALGORITHM``,
``baselines.rule_based:ALGORITHM``), so ``icarus train`` / ``evaluate`` / ``plot`` / ``--resume``
work on their run folders unchanged. Nothing is imported here: torch loads only for DQN.
See docs/baselines.md.
"""
