"""Per-module perceptual requests: a subsumption stack driving an active-perception env (issue 16).

On ``pharos-multilane-active-v0`` the robot sees nothing of the road until it requests a sensor
(``envs.active_perception``). A stack asks per module, in priority order (highest first): first the
sensors the module's applicability condition reads, then, only if the module applies, the sensors
of its own percepts. An inapplicable module therefore makes no requests of its own: the default
stack's lane-change module (applicable when ``gap_ahead`` < 200 ft) costs one look ahead on a free
road and the four side looks only behind a close car. Proprioception (speed, lane) needs no
request. When every applicable module has its readings, the stack's own command answers
(``SubsumptionStack.predict`` on the readings in the passive order; an unread percept reads
``envs.sensors.NONE_READING``, which only inapplicable modules would see). The default stack needs
up to five requests behind a close car: give the env ``active_perception.max_requests: 5``; with
fewer the stack commands on what it has read when the subcycle is full.

The requests are planned from applicability, not learned (the learned alternative is
``icarus.active_agent.ActiveIcarus``); each module's learner is the one trained on the passive task.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from envs.sensors import NONE_READING, SENSOR_PERCEPTS
from subsumption.module import Module

SENSOR_OF_PERCEPT = {p: sensor for sensor, percepts in SENSOR_PERCEPTS.items() for p in percepts}
"""Percept -> the sensor that reads it (proprioception, e.g. speed, is not here: always read)."""


def sensors_for(percepts: Sequence[str], available: Sequence[str]) -> list[str]:
    """The sensors (of ``available``) that read ``percepts``, in first-use order."""
    out: list[str] = []
    for p in percepts:
        sensor = SENSOR_OF_PERCEPT.get(p)
        if sensor is not None and sensor in available and sensor not in out:
            out.append(sensor)
    return out


class ModuleRequests:
    """The requests a stack's modules make on one active env.

    :param modules: the stack's modules, highest priority first (``SubsumptionStack.modules``)
    :param passive_names: the percept names the stack was built on (its modules' observation order)
    :param active_names: the active env's ``percept_names``
    :param sensors: the active env's ``sensor_names``
    """

    def __init__(
        self,
        modules: Sequence[Module],
        passive_names: Sequence[str],
        active_names: Sequence[str],
        sensors: Sequence[str],
    ) -> None:
        self.modules = list(modules)
        active = list(active_names)
        missing = [p for p in passive_names if p not in active]
        if missing:
            raise ValueError(f"the active env has no percept {missing[0]!r}; its percepts are: {', '.join(active)}")
        self._take = [active.index(p) for p in passive_names]
        self._dims = {s: [active.index(p) for p in SENSOR_PERCEPTS[s] if p in active] for s in sensors}
        #: per module: (sensors its applicability reads, sensors of its own percepts)
        self.plan = [
            (
                sensors_for(m.applicability.config.percepts(), sensors),
                sensors_for([passive_names[i] for i in m.view.indices.tolist()], sensors),
            )
            for m in self.modules
        ]

    def passive(self, observation) -> np.ndarray:
        """The active observation in the stack's percept order (unread percepts: NONE_READING)."""
        return np.asarray(observation, dtype=np.float32)[self._take]

    def read(self, observation, sensor: str) -> bool:
        values = np.asarray(observation)
        return any(values[d] != NONE_READING for d in self._dims[sensor])

    def next_request(self, observation) -> str | None:
        """The next sensor to request this decision, or None when the stack can command."""
        passive = None
        for module, (for_condition, own) in zip(self.modules, self.plan):
            for sensor in for_condition:
                if not self.read(observation, sensor):
                    return sensor
            passive = self.passive(observation) if passive is None else passive
            if not module.applies(passive):
                continue
            for sensor in own:
                if not self.read(observation, sensor):
                    return sensor
        return None


class ActiveStackDriver:
    """A trained :class:`~subsumption.stack.SubsumptionStack` driving an active-perception env:
    ``predict`` returns the next request of :class:`ModuleRequests`, then the stack's command.

    :param stack: the stack (trained on the passive task with the same percepts)
    :param env: the active env (``pharos-multilane-active-v0``), for its percepts and sensors
    """

    def __init__(self, stack, env) -> None:
        u = env.unwrapped
        self.stack = stack
        self.requests = ModuleRequests(stack.modules, stack.percept_names, u.percept_names, u.sensor_names)
        self._action = {name: u.request_action(name) for name in u.sensor_names}
        self._made_dim = list(u.percept_names).index("requests_made")
        self.max_requests = u.max_requests

    def predict(self, observation, state=None, episode_start=None, deterministic: bool = True):
        """A request action while a module still needs a reading (and the subcycle has room), else the command."""
        obs = np.asarray(observation)
        sensor = self.requests.next_request(obs)
        if sensor is not None and obs[self._made_dim] < self.max_requests:
            return np.int64(self._action[sensor]), None
        action, _ = self.stack.predict(self.requests.passive(obs), deterministic=deterministic)
        return np.int64(action), None
