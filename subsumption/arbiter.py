"""The arbiter: per command channel, the highest-priority applicable module's command wins.

Layers are ordered, highest priority first. For each channel (``longitudinal``: the seven
accelerations; ``lateral``: keep/left/right) the arbiter walks that channel's modules in order;
the first whose applicability condition holds *wins* the channel and *suppresses* every module
below it on the same channel (Mahadevan & Connell's subsumption; modules on the other channel are
untouched). Only the winner is asked for a command. A channel no module claims gets the stack's
default command (config ``defaults``; ``0`` ft/s^2 and ``keep`` unless changed). The two channel
commands compose into one env action with :func:`envs.commands.encode_command`; on a one-lane env
(``Discrete(7)``) the lateral channel must stay at ``keep``.

``arbitration: most_cautious`` (an option; ``priority`` above is the paper's and the default) asks
*every* applicable longitudinal module for its command and executes the lowest acceleration; its
module is the winner (ties: the higher priority) and the other applicable ones count as suppressed.
The lateral channel stays by priority (no lane change is "more cautious" than another).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field

from envs.commands import encode_command
from subsumption.module import Module
from subsumption.percept_view import CHANNEL_COMMANDS, CHANNELS

ARBITRATIONS = ("priority", "most_cautious")
"""priority: the paper's (Mahadevan & Connell's) fixed priority; most_cautious: the lowest acceleration
of the applicable longitudinal modules (an option, chosen here)."""

#: documented defaults for an unclaimed channel: no acceleration, keep the lane
DEFAULT_COMMANDS: dict[str, float | str] = {"longitudinal": 0.0, "lateral": "keep"}


@dataclass
class Decision:
    """What the arbiter decided for one observation."""

    action: int
    """the env action (``encode_command`` of the two channel commands)"""
    commands: dict[str, float | str]
    """channel -> command executed (acceleration ft/s^2, lane change)"""
    indices: dict[str, int]
    """channel -> index of that command in its channel"""
    winners: dict[str, int | None]
    """channel -> position of the winning module in the stack, None when the default applied"""
    suppressed: list[int] = field(default_factory=list)
    """positions of applicable modules that a higher module on their channel suppressed"""


class Arbiter:
    """Fixed-priority arbitration over ``modules`` (highest priority first).

    :param modules: the stack's modules in priority order
    :param defaults: channel -> command for an unclaimed channel (values of ``CHANNEL_COMMANDS``)
    :param lateral: whether the env takes lane changes (``Discrete(21)``) or only accelerations
    :param arbitration: ``priority`` (the paper's) or ``most_cautious`` (module docstring)
    """

    def __init__(
        self,
        modules: Sequence[Module],
        defaults: Mapping[str, float | str] | None = None,
        lateral: bool = True,
        arbitration: str = "priority",
    ) -> None:
        if arbitration not in ARBITRATIONS:
            raise ValueError(f"arbitration must be one of {', '.join(ARBITRATIONS)}, got {arbitration!r}")
        self.arbitration = arbitration
        defaults = {**DEFAULT_COMMANDS, **(defaults or {})}
        self.modules = list(modules)
        self.lateral = lateral
        self.default_indices = {}
        for channel in CHANNELS:
            commands = CHANNEL_COMMANDS[channel]
            if defaults[channel] not in commands:
                raise ValueError(
                    f"default {channel} command must be one of {list(commands)}, got {defaults[channel]!r}"
                )
            self.default_indices[channel] = commands.index(defaults[channel])
        if not lateral:
            if defaults["lateral"] != "keep":
                raise ValueError("a one-lane env takes no lane changes: the default lateral command must be 'keep'")
            for module in self.modules:
                if module.channel == "lateral":
                    raise ValueError(
                        f"module {module.name!r} drives the lateral channel, but the env takes no lane changes"
                    )
        self.by_channel = {c: [i for i, m in enumerate(self.modules) if m.channel == c] for c in CHANNELS}

    def decide(self, observation, choose: Callable[[int, Module], int]) -> Decision:
        """Arbitrate for one full observation; ``choose(position, module)`` is the winner's command index."""
        indices: dict[str, int] = {}
        winners: dict[str, int | None] = {}
        suppressed: list[int] = []
        modules = self.modules
        for channel, positions in self.by_channel.items():
            if channel == "longitudinal" and self.arbitration == "most_cautious":
                winners[channel], indices[channel] = self._most_cautious(observation, positions, choose, suppressed)
                continue
            winner = None
            for i in positions:
                if modules[i].applies(observation):
                    if winner is None:
                        winner = i
                    else:
                        suppressed.append(i)
            winners[channel] = winner
            indices[channel] = self.default_indices[channel] if winner is None else int(choose(winner, modules[winner]))
        commands = {c: CHANNEL_COMMANDS[c][indices[c]] for c in CHANNELS}
        action = encode_command(commands["longitudinal"], commands["lateral"], lateral=self.lateral)
        return Decision(action=action, commands=commands, indices=indices, winners=winners, suppressed=suppressed)

    def _most_cautious(
        self, observation, positions: list[int], choose: Callable[[int, Module], int], suppressed: list[int]
    ) -> tuple[int | None, int]:
        """(winner, command index): the lowest acceleration any applicable module asks for."""
        asked = [(int(choose(i, self.modules[i])), i) for i in positions if self.modules[i].applies(observation)]
        if not asked:
            return None, self.default_indices["longitudinal"]
        index, winner = min(asked)  # accelerations ascend with the index; ties: the higher priority
        suppressed.extend(i for _, i in asked if i != winner)
        return winner, index
