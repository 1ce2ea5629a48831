"""Icarus: the paper's Dyna agent (tabular Q-learning with prioritized sweeping).

``from icarus import Icarus`` gives the agent (:mod:`icarus.agent`); its hyperparameters are
:class:`icarus.IcarusConfig`. The package holds the paper's four components (learner, policy,
interface, world model), the Q-table, the planners and the Stable-Baselines3-style surface they
are driven through; it does not import torch or Stable-Baselines3 (an agent given an env imports
SB3's VecEnv and logger then). The experiment runner is the separate package ``lab``.
"""

from icarus.agent import Icarus
from icarus.config import IcarusConfig
from icarus.version import __version__

__all__ = ["Icarus", "IcarusConfig", "__version__"]
