"""``ActiveIcarus``: an Icarus that learns where to look as well as how to drive (paper section 5).

The paper's Icarus "uses what may be termed passive perception"; it points to Whitehead and Ballard
(1991, "Learning to perceive and act by trial and error", Machine Learning 7: 45-83), whose agent
learns perceptual actions (where to focus its attention) beside overt ones, and who found that
active perception *aliases* world states: one internal state stands for world states that need
different actions, and one-step Q-learning on such a state does not settle. Their Lion algorithm
detects the inconsistent internal states and suppresses them, so that a consistent one is used.

**Internal state.** The discretised readings of *this decision's* requests (plus proprioception),
the observation of an active-perception env (``pharos-multilane-active-v0``): a sensor not read
reads "none", which has a bin of its own. Nothing is remembered from earlier decisions: the command
clears the readings, so the table stays Markov in the readings and the agent must look again where
it matters (a memory would be a different agent, and a larger table).

**Actions.** One Q-table over the perceptual actions (requests) and the motor actions (commands),
learned by the unchanged Icarus learner (prioritized sweeping over the deterministic world model):
a request is a transition from the readings before it to the readings after it, rewarded with its
cost, discounted by ``gamma`` like every step.

**Aliasing (Lion-style suppression).** Whitehead and Ballard's Lion rests on a deterministic world
and one-step Q-learning: a *consistent* internal state-action always has the same outcome, so an
update that sharply *lowers* its value (a negative error) marks an inconsistent state, and Lion
suppresses it (its value is reset so it is never chosen again as the lion, the state the overt
action is taken from). Here, with Icarus' deterministic world model, a motor update of pair
``(x, a)`` is an *inconsistency* when the pair was tried before, the new outcome (next state,
reward, end) differs from the one the model recorded, and the error ``r + gamma V(y) - Q(x, a)``
is below ``-aliasing_threshold``. Such an ``x`` is *suppressed*: while this decision can still
look (fewer than ``max_requests`` requests made and a sensor not read yet), its motor actions are
withheld from the policy (greedy and exploring alike), so the agent makes another request and acts
from a richer, consistent internal state. Lion chooses among the internal states of one subcycle;
this agent's subcycle is sequential (each request refines one internal state), so suppressing a
state means looking on from it. ``aliasing="none"`` turns detection and suppression off (the
comparison's plain active Icarus). The updates themselves are the learner's, unchanged.
"""

from __future__ import annotations

import math
from typing import Any, Literal

import numpy as np
from pydantic import Field

from icarus.agent import Icarus
from icarus.config import IcarusConfig, Integer, Real
from icarus_common.sb3_surface import env_attribute

ALIASING_METHODS = ("suppress", "none")


class ActiveIcarusConfig(IcarusConfig):
    """Hyperparameters of :class:`ActiveIcarus`: Icarus' plus the aliasing handling."""

    aliasing: Literal[ALIASING_METHODS] = Field(
        "suppress",
        description="suppress: detect inconsistent internal states and withhold their motor actions while the "
        "agent can still look (after Whitehead and Ballard 1991's Lion algorithm); none: no aliasing handling",
    )
    aliasing_threshold: Real = Field(
        1.0,
        ge=0.0,
        description="an update lowering Q(x, a) by more than this, on an outcome differing from the recorded "
        "one, marks x inconsistent. 1.0: chosen here, the command filter's penalty (a collision costs 10; a "
        "decision's progress is about 0.3), so ordinary traffic noise does not suppress",
    )
    aliasing_count: Integer = Field(
        1,
        ge=1,
        description="inconsistencies of a state before it is suppressed. 1: Lion suppresses on the first",
    )


ACTIVE_DEFAULTS = ActiveIcarusConfig()


class ActiveIcarus(Icarus):
    """Icarus on an active-perception env: Q-values for requests and commands, Lion-style suppression.

    The env must say which actions are requests (``perceptual_actions``), which percepts each reads
    (``request_percepts``), the "none" reading (``none_reading``) and ``max_requests``, and name a
    ``requests_made`` percept, as ``pharos-multilane-active-v0`` does. Every other argument is
    Icarus' (:class:`icarus.agent.Icarus`, :class:`icarus.config.IcarusConfig`); suppression works
    through Icarus' :meth:`allowed_actions` hook, so acting and predicting are Icarus' own.

    :param aliasing: ``"suppress"`` (Lion-style) or ``"none"``
    :param aliasing_threshold: how far an update must lower Q(x, a) to mark ``x`` inconsistent
    :param aliasing_count: inconsistencies of a state before it is suppressed
    """

    tb_log_name = "ActiveIcarus"
    config_model = ActiveIcarusConfig

    def __init__(
        self,
        *args,
        aliasing: str = ACTIVE_DEFAULTS.aliasing,
        aliasing_threshold: float = ACTIVE_DEFAULTS.aliasing_threshold,
        aliasing_count: int = ACTIVE_DEFAULTS.aliasing_count,
        **kwargs,
    ) -> None:
        self._more_hyperparameters = dict(
            aliasing=aliasing, aliasing_threshold=aliasing_threshold, aliasing_count=aliasing_count
        )
        super().__init__(*args, **kwargs)

    # What the env says about its requests -------------------------------------------------------
    def _read_env(self, env) -> None:
        names = env_attribute(env, "percept_names")
        perceptual = env_attribute(env, "perceptual_actions")
        reads = env_attribute(env, "request_percepts")
        none, most = env_attribute(env, "none_reading"), env_attribute(env, "max_requests")
        if None in (names, perceptual, reads, none, most) or "requests_made" not in names:
            raise ValueError(
                "ActiveIcarus needs an active-perception env (perceptual_actions, request_percepts, none_reading, "
                "max_requests and a requests_made percept), e.g. pharos-multilane-active-v0"
            )
        self._set_requests(list(names), [int(a) for a in perceptual], reads, float(none), int(most))

    def _set_requests(self, names, perceptual, reads, none_reading: float, max_requests: int) -> None:
        self.perceptual_actions = tuple(perceptual)
        self.none_reading = none_reading
        self.max_requests = max_requests
        self._made_dim = names.index("requests_made")
        self._request_dims = {int(a): [names.index(p) for p in reads[a]] for a in reads}
        self._request_percepts = {int(a): list(reads[a]) for a in reads}

    def _setup(self, interface, settings, seed) -> None:
        super()._setup(interface, settings, seed)
        self.aliasing = settings.aliasing
        self.aliasing_threshold = settings.aliasing_threshold
        self.aliasing_count = settings.aliasing_count
        #: inconsistencies seen per internal state (state -> count)
        self.inconsistencies: dict[int, int] = {}
        #: internal states suppressed (their motor actions withheld while the agent can look)
        self.suppressed: set[int] = set()

    # Acting ----------------------------------------------------------------------------------
    def allowed_actions(self, observation, state: int) -> list[int] | None:
        """Action indices the policy may choose in ``state`` (None: all): a suppressed state that can
        still look may only look, at a sensor not read this decision."""
        if state not in self.suppressed:
            return None
        values = observation.tolist() if isinstance(observation, np.ndarray) else list(observation)
        if values[self._made_dim] >= self.max_requests:
            return None
        unread = [
            self.interface.action_index(a)
            for a in self.perceptual_actions
            if all(values[d] == self.none_reading for d in self._request_dims[a])
        ]
        return unread or None

    # Learning --------------------------------------------------------------------------------
    def _update(self, obs, action, reward: float, next_obs, terminated: bool) -> int:
        if self.aliasing == "suppress" and int(action) not in self.perceptual_actions:
            self._detect_inconsistency(obs, action, reward, next_obs, terminated)
        return super()._update(obs, action, reward, next_obs, terminated)

    def _detect_inconsistency(self, obs, action, reward: float, next_obs, terminated: bool) -> None:
        interface = self.interface
        x, y = interface.state(obs), interface.state(next_obs)
        key = x * interface.n_actions + interface.action_index(action)
        recorded = self._recorded_outcome(key)
        terminal = bool(terminated)
        r = float(reward)
        if recorded is None or recorded == (y, r, terminal):
            return
        target = r if terminal else r + self.gamma * self.q_table.state_values[y]
        if target - self.q_table.values[key] < -self.aliasing_threshold:
            count = self.inconsistencies.get(x, 0) + 1
            self.inconsistencies[x] = count
            if count >= self.aliasing_count:
                self.suppressed.add(x)

    def _recorded_outcome(self, key: int) -> tuple[int, float, bool] | None:
        outcome = getattr(self.world_model, "outcome", None)
        if outcome is not None:  # the deterministic model: the last outcome
            return outcome(key)
        # the counts model keeps no single outcome: any earlier try counts as a different one
        return (-1, math.nan, False) if self.world_model.is_tried(key) else None

    def _record_training(self, logger) -> None:
        super()._record_training(logger)
        logger.record("train/suppressed_states", len(self.suppressed))

    # Persistence -----------------------------------------------------------------------------
    def _save_more(self, header: dict[str, Any]) -> None:
        header["active_perception"] = {
            "perceptual_actions": list(self.perceptual_actions),
            "request_percepts": {str(a): p for a, p in self._request_percepts.items()},
            "none_reading": self.none_reading,
            "max_requests": self.max_requests,
        }

    def _load_more(self, header: dict[str, Any]) -> None:
        a = header["active_perception"]
        names = list(self.interface.discretizer.percept_names)
        reads = {int(k): v for k, v in a["request_percepts"].items()}
        self._set_requests(names, a["perceptual_actions"], reads, float(a["none_reading"]), int(a["max_requests"]))

    def _more_parameters(self) -> dict[str, np.ndarray]:
        """The suppressed states and the inconsistencies counted per state."""
        states = sorted(self.inconsistencies)
        return {
            "suppressed": np.array(sorted(self.suppressed), dtype=np.int64),
            "inconsistent_states": np.array(states, dtype=np.int64),
            "inconsistent_counts": np.array([self.inconsistencies[s] for s in states], dtype=np.int64),
        }

    def _set_more_parameters(self, arrays: dict[str, np.ndarray]) -> None:
        if "suppressed" not in arrays:  # (set_parameters gives all three or none)
            return
        self.suppressed = set(arrays["suppressed"].tolist())
        counts = zip(arrays["inconsistent_states"].tolist(), arrays["inconsistent_counts"].tolist())
        self.inconsistencies = {int(s): int(c) for s, c in counts}
