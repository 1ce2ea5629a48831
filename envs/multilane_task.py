"""``pharos-multilane-v0``: acceleration and lane changes on a multi-lane segment."""

from __future__ import annotations

from envs.env_config import MultilaneConfig, MultilaneV1Config
from envs.pharos_env import PharosEnv


class PharosMultilaneEnv(PharosEnv):
    """
    Learn acceleration and lane-change control among slower traffic on a multi-lane highway.

    ## Description
    The acceleration task (see ``PharosAccelEnv``: 3500 ft segment, start at 0 ft and 0 ft/s, speed
    limit 66 ft/s) on ``lanes_count`` parallel lanes (default 3; lane 0 is the leftmost). The robot
    starts in ``initial_lane`` (default: the rightmost). Default traffic: six IDM zombies at 40 and
    50 ft/s, 300 ft apart from 300 ft, placed round robin from the rightmost lane, so every lane is
    blocked by a slower car and changing lanes to pass pays. Zombies keep their lanes unless
    ``zombies.lane_changes`` enables highway-env's MOBIL. Zombies wrap from the end to the start.
    Paper section 2 describes Pharos' multi-lane highways and the crash on "a change over to the next
    lane on the right when the robot is already in the rightmost lane": here it is filtered.

    ## Action Space
    ``Discrete(21)``: index = lane_change_index * 7 + acceleration_index, with
    ``envs.LANE_CHANGES = ("keep", "left", "right")`` and ``envs.ACCELERATIONS_FTPS2``. Use
    ``env.unwrapped.encode_command(acceleration_ftps2, lane_change)`` and ``decode_command(action)``.
    The acceleration holds for the decision interval; a lane change sets the target lane and
    highway-env's lateral controller steers there (about 1.5 s = 3 decisions at 40-60 ft/s; longer
    at low speed, and not at all at a standstill). A lane change is "under way" until the robot is
    within 1 ft of the target lane's centre. An index outside 0..20 raises ValueError.

    ## Observation Space
    ``Box(float32)`` of named percepts (``env.unwrapped.percept_names``). Default: ``speed`` (ft/s),
    ``gap_ahead`` (ft), ``lane_index`` (0 = leftmost), ``gap_ahead_left``, ``gap_behind_left``,
    ``gap_ahead_right``, ``gap_behind_right`` (ft, bumper to bumper in the adjacent lanes),
    ``lane_change_active`` (0/1); ``closing_speed`` on request. Gaps read sensor_range_ft (500 ft)
    when no car is within range, and 0 ("blocked") for a lane that does not exist or a car alongside.

    ## Rewards
    As ``PharosAccelEnv``, plus immediate ``lateral_filter_reward`` (default -1) for a lane change
    that is filtered: "left_from_leftmost_lane", "right_from_rightmost_lane",
    "lane_change_in_progress". The lateral part is dropped; the acceleration part is executed.
    Changing into an occupied lane is not filtered: it is a collision (delayed penalty, termination).

    ## Episode End
    As ``PharosAccelEnv``: truncated at the end of the segment or at max_lap_time_s, terminated on
    collision; then ``step()`` raises gymnasium's ``ResetNeeded`` until ``reset()``.

    ## Arguments
    ```python
    import gymnasium as gym, envs
    env = gym.make("pharos-multilane-v0", config={"lanes_count": 2, "zombies": {"count": 4}})
    env.unwrapped.encode_command(10, "left")  # -> 12
    ```
    All ``PharosAccelEnv`` keys, plus lanes_count (3, 1..8) and initial_lane (None = rightmost, or
    0..lanes_count-1); percepts may be any of the nine above, starting with "speed", "gap_ahead".
    Zombie defaults: count 6, first_position_ft 300, spacing_ft 300, desired_speeds_ftps [40, 50].
    The model is ``envs.env_config.MultilaneConfig`` (validated: ``env.unwrapped.settings``);
    docs/environment.md tables every key with its type, bounds and source.

    ## Version History
    - v0: Initial version (Icarus issue #2). Later, with unchanged trajectories: the config became a
      pydantic model with stricter checks, and a step after the lap's end raises ResetNeeded (issue 17).
    """

    LATERAL = True
    config_model = MultilaneConfig
    settings: MultilaneConfig

    @property
    def lanes_count(self) -> int:
        return self.settings.lanes_count

    def initial_lane(self) -> int:
        lane = self.settings.initial_lane
        return self.lanes_count - 1 if lane is None else lane


class PharosMultilaneV1Env(PharosMultilaneEnv):
    """
    ``pharos-multilane-v1``: the multi-lane task on seeded random traffic, and a return that ranks laps.

    As ``PharosMultilaneEnv`` (same actions, percepts, dynamics, episode end), except:

    ## Traffic
    Drawn on every ``reset()`` from the env's seed (the ``traffic:`` section, envs/traffic.py):
    ``traffic.preset`` "light" (6 vehicles per mile per lane, a Poisson count: about 12 zombies on
    the default 3 lanes, twice v0's six; light keeps a step about 2x v0's cost, see
    benchmarks/env_speed.py), lanes uniform, positions uniform from 100 ft with at least 100 ft
    bumper to bumper, desired speeds uniform in 35..60 ft/s (below the limit: passing pays). Presets
    light / medium / heavy are 6 / 12 / 20 vehicles per mile per lane (``envs.env_config.TRAFFIC_PRESETS``).
    ``info["traffic"]`` of ``reset()`` and ``env.unwrapped.lap_traffic`` say what was drawn.

    ## Rewards
    As v0 plus ``time_reward`` (-0.02) per second of lap time, so among clean laps a faster lap has
    a strictly higher undiscounted return.

    ## Version History
    - v1: seeded random traffic; time term in the reward (Icarus issues 11, 12).
    - v0: six fixed zombies (``PharosMultilaneEnv``).
    """

    config_model = MultilaneV1Config
    settings: MultilaneV1Config
