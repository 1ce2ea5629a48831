"""A subsumption module: a learner, its percepts, its command channel, when it applies, its reward.

A learning module's learner is an :class:`icarus_common.protocols.ModuleLearner` (Icarus is one):
``act(observation, previous_state) -> (action, state)`` chooses as its own ``learn`` would,
``observe(obs, action, reward, next_obs, terminated, truncated)`` learns one real step and
``predict(...)`` answers SB3-style, all on the module's
:class:`~subsumption.percept_view.PerceptView` (its percepts in, its channel's action index out).
The ``state`` a learner returns is one integer (Icarus' table row, the previous state of its bias
from past experience); the stack carries it from step to step for the module. A hand-written
module (``safety_brake``) offers only ``predict``.

Choosing a command while the stack *learns* goes through ``act`` (for Icarus: its epsilon-greedy
policy with its ``policy`` generator), so a stochastic ``predict`` (its ``predict`` generator)
never changes what learning does.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from icarus_common.protocols import ModuleLearner
from subsumption.applicability import Condition
from subsumption.module_rewards import ModuleReward
from subsumption.percept_view import CHANNEL_COMMANDS, PerceptView

NO_STATE = -1
"""A module's carried state when it has none (it did not drive the previous step, or keeps none)."""


class Module:
    """One layer of a subsumption stack.

    :param name: unique within the stack (names the layer in logs, saves and errors)
    :param kind: the registered module type it was built from (``subsumption.layers``)
    :param learner: see the module docstring
    :param view: the module's percepts and channel
    :param applicability: when the module may claim its channel (over the *full* observation)
    :param reward: its own reward from ``info``; None for a module that does not learn
    :param learns: whether the stack hands it the transitions of the steps it drove
    :param terminal_on_exit: a transition into a situation where the module does not apply is terminal
        for its learner (its episode ends when it stops applying)
    """

    def __init__(
        self,
        name: str,
        kind: str,
        learner: Any,
        view: PerceptView,
        applicability: Condition,
        reward: ModuleReward | None,
        learns: bool,
        terminal_on_exit: bool = False,
    ) -> None:
        if learns and reward is None:
            raise ValueError(f"module {name!r} learns, so it needs a reward")
        self.name = name
        self.kind = kind
        self.learner = learner
        self.view = view
        self.channel = view.channel
        self.commands = CHANNEL_COMMANDS[view.channel]
        self.applicability = applicability
        self.reward = reward
        self.learns = learns
        self.terminal_on_exit = terminal_on_exit
        self._acts = isinstance(learner, ModuleLearner)

    def applies(self, observation) -> bool:
        return self.applicability(observation)

    def command(
        self, observation, previous: int = NO_STATE, *, learning: bool = False, deterministic: bool = False
    ) -> tuple[int, int]:
        """``(channel action index, state to carry)`` for one full observation.

        ``previous`` is the state this module carried from the previous step (``NO_STATE``: none).
        """
        view = self.view.select(observation)
        learner = self.learner
        if learning and self._acts:
            index, state = learner.act(view, None if previous < 0 else previous)
            return int(index), int(state)
        action, state = learner.predict(
            view,
            state=None if previous < 0 else np.array([previous], dtype=np.int64),
            deterministic=bool(deterministic and not learning),
        )
        index = int(np.asarray(action).reshape(-1)[0])
        if not 0 <= index < len(self.commands):
            raise ValueError(
                f"module {self.name!r} chose action {index}, outside its {self.channel} channel "
                f"(0..{len(self.commands) - 1})"
            )
        carried = NO_STATE if state is None else int(np.asarray(state).reshape(-1)[0])
        return index, carried

    def learn(
        self, observation, action_index: int, info: dict, next_observation, terminated: bool, truncated: bool
    ) -> float:
        """Hand the learner one transition of a step it drove, with its own reward; returns the reward.

        With ``terminal_on_exit`` the step is terminal for the learner when the module does not apply
        to ``next_observation`` (``truncated`` then changes nothing: a terminal step never bootstraps).
        """
        reward = self.reward(info)
        if self.terminal_on_exit and not terminated:
            terminated = not self.applies(next_observation)
        self.learner.observe(
            self.view.select(observation),
            action_index,
            reward,
            self.view.select(next_observation),
            terminated,
            truncated,
        )
        return reward
