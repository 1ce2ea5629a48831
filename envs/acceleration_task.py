"""``pharos-accel-v0``: the paper's acceleration-control task on a single-lane segment."""

from __future__ import annotations

from envs.env_config import AccelConfig, AccelV1Config
from envs.pharos_env import PharosEnv

SLOWER_LEADER_CONFIG = {
    "zombies": {"count": 1, "first_position_ft": 300.0, "desired_speeds_ftps": [40.0]},
}
"""A leader 300 ft ahead driving at 40 ft/s: the speed limit is unreachable until the leader wraps,
so the robot must follow it (gap_ahead shrinks when it drives faster than 40 ft/s)."""


class PharosAccelEnv(PharosEnv):
    """
    Learn acceleration control of a robot car on a single-lane highway (Pharos/R, paper section 3).

    ## Description
    A straight 3500 ft one-lane segment. The robot starts every lap at 0 ft with speed 0 ft/s and
    the speed limit is 66 ft/s (paper section 3). Zombie cars are highway-env IDM drivers in the
    lane ahead; a zombie that passes the end of the segment wraps to its start, placed far enough
    behind any car in its lane to stop behind it with its maximum IDM braking. The robot may exceed
    the limit (that is what the penalty is for) up to a physical top speed (default 120 ft/s), and its
    speed never goes below 0. Default traffic: two zombies faster than the limit (80 and 90 ft/s, from
    400 ft, 1000 ft apart) so the limit is always reachable as in the paper's Figure 4.
    ``envs.acceleration_task.SLOWER_LEADER_CONFIG`` (one 40 ft/s leader 300 ft ahead) makes car
    following matter.

    Built from highway-env: ``Road``/``StraightLane`` (metres internally), a ``ControlledVehicle``
    subclass for the robot, an ``IDMVehicle`` subclass for zombies, ``EnvViewer`` for frames.

    ## Action Space
    ``Discrete(7)``: index i commands ``envs.ACCELERATIONS_FTPS2[i]`` =
    ``(-20, -10, -5, 0, 5, 10, 20)[i]`` ft/s^2 (paper section 3). The commanded acceleration holds
    for the whole decision interval (1 / policy_frequency = 0.5 s by default; 5 physics frames):
    the robot has no speed controller that could override it. Anything else (8, 2.5, inf, nan, "3")
    raises ValueError: a caller bug, not an inappropriate command.

    ## Observation Space
    ``Box(float32)`` of named percepts, names in ``env.unwrapped.percept_names``:
    - 0 ``speed``: robot speed, ft/s, in [0, top_speed_ftps];
    - 1 ``gap_ahead``: bumper-to-bumper gap to the next car ahead in the lane, ft, in
      [0, sensor_range_ft]; reads sensor_range_ft (default 500 ft) when no car is within range;
    - optional ``closing_speed``: robot speed minus the leader's, ft/s; 0 with no car in range.
    The paper's Icarus "requests information ... about the robot's speed and the distance to the
    next car" (section 3): those are the first two, always.

    ## Rewards
    Immediate (paper section 2, "calculated in the command-filtering code"): braking at a standstill
    is executed as 0 ft/s^2 and costs ``longitudinal_filter_reward`` (default -1).
    Delayed (computed after the simulation step), unweighted terms in ``info["rewards"]``:
    ``progress`` = ft advanced in the step, ``speed_limit`` = seconds of the step above the limit,
    ``collision`` = 1 if crashed. Step reward = immediate penalty + ``progress_reward`` (0.01 per ft)
    x progress + ``speed_limit_reward`` (-2 per s) x speed_limit + ``collision_reward`` (-10) x collision.
    Why these weights: laps are truncated, not terminated, so the task is continuing and a discount
    near 1 maximises reward per second. Below the limit that rate is 0.01 x speed (0.66/s at 66 ft/s);
    above it the 2/s penalty exceeds all the progress the robot can make even at top speed
    (0.01 x 120 = 1.2/s), so a second over the limit is a net loss at every speed, not merely a
    smaller gain (with -1/s, cruising at 120 ft/s would still pay +0.2/s, and a learner that finds
    the top speed first can settle there: measured in the reproduction, see README). The best policy
    reaches the limit quickly (+20 ft/s^2) and cruises just below it; with 2.5 ft/s speed steps
    (5 ft/s^2 for 0.5 s) that is 65 ft/s (the paper's "coarse control"). A filtered command costs
    about 3 decisions of progress; a collision about 30, plus the lost future of a terminated episode.

    ## Episode End
    - Truncation (``truncated=True``), the lap is over and the task goes on: the robot reaches the end
      of the segment (position >= segment_length_ft), or the lap time reaches max_lap_time_s (300 s;
      a lap at the limit takes about 56 s = 112 decisions). ``reset()`` returns the robot to the start
      at 0 ft/s, "to repeat the task" (paper section 3).
    - Termination (``terminated=True``): the robot collides with a zombie.
    - After either, ``step()`` raises gymnasium's ``ResetNeeded`` until ``reset()``.

    ## Information
    ``rewards``, ``filtered`` (list of reasons, [] when accepted: "brake_at_standstill"),
    ``immediate_penalty``, ``filter_penalties`` {"longitudinal", "lateral"}, ``position_ft`` (lap
    distance), ``speed_ftps``, ``lane``, ``lap_time_s``, ``crashed``, ``acceleration_ftps2``
    (executed), ``lane_change`` (executed, always "keep"), ``speed_limit_ftps``; plain Python values.

    ## Arguments
    ```python
    import gymnasium as gym, envs
    gym.make("pharos-accel-v0", render_mode="rgb_array", config={"zombies": {"count": 0}})
    ```
    Config keys (feet, seconds; an unknown key, a wrong type, a non-finite number or an out-of-range
    value raises a one-line ValueError naming it). The model is ``envs.env_config.AccelConfig``
    (validated: ``env.unwrapped.settings``); docs/environment.md tables every key with its type,
    bounds and source. Defaults: simulation_frequency 10 Hz, policy_frequency 2 Hz (paper silent:
    0.5 s per decision is fine enough for 5 ft/s^2 steps and gives ~100 decisions per lap),
    segment_length_ft 3500,
    speed_limit_ftps 66, top_speed_ftps 120, max_lap_time_s 300, sensor_range_ft 500 (paper silent),
    percepts ["speed", "gap_ahead"] (+ "closing_speed"), zombies {count 2, first_position_ft 400,
    spacing_ft 1000, desired_speeds_ftps [80, 90] (cycled), lane_changes False, position_jitter_ft 0,
    speed_jitter_ftps 0 (uniform jitter from the env's seed)}, progress_reward 0.01,
    speed_limit_reward -2, collision_reward -10, longitudinal_filter_reward -1,
    lateral_filter_reward -1 (unused here), and highway-env's rendering keys screen_width,
    screen_height, centering_position, scaling, show_trajectories, render_agent,
    offscreen_rendering, real_time_rendering.

    ## Version History
    - v0: Initial version (Icarus issue #2). Later, with unchanged trajectories: the config became a
      pydantic model with stricter checks, and a step after the lap's end raises ResetNeeded (issue 17).
    """

    LATERAL = False
    config_model = AccelConfig


class PharosAccelV1Env(PharosAccelEnv):
    """
    ``pharos-accel-v1``: the paper's acceleration task with a random leader, and a return that ranks laps.

    As ``PharosAccelEnv`` (same actions, percepts, dynamics, episode end), except:

    ## Traffic
    Drawn on every ``reset()`` from the env's seed (the ``traffic:`` section, envs/traffic.py): in half
    of the laps (``traffic.presence_probability`` 0.5) one IDM leader, placed uniformly 200..1500 ft
    ahead, at a desired speed uniform in 30..60 ft/s, below the limit, so the paper's percept "distance
    to the next car" has to be learned from; the other half an empty road. ``info["traffic"]`` of
    ``reset()`` and ``env.unwrapped.lap_traffic`` say what was drawn. ``zombies.count`` is 0; set
    ``traffic: null`` (and zombies.*) for fixed traffic.

    ## Rewards
    As v0 plus ``time_reward`` (-0.02) per second of lap time (``info["rewards"]["time"]``: the step's
    seconds), so among clean laps a faster lap has a strictly higher undiscounted return
    (35 - 0.02 x lap time); ``envs.env_config.V1_TIME_REWARD`` says why this value.

    ## Version History
    - v1: random leader in half of the laps; time term in the reward (Icarus issues 11, 12).
    - v0: the paper's fixed traffic (``PharosAccelEnv``).
    """

    config_model = AccelV1Config
