"""Named sensors for active perception: what one perceptual request returns (paper section 5).

The paper's Icarus "makes the same perceptual requests at each time step"; Ulysses "makes
perceptual requests based on the current situation". A sensor here is one such request: a name and
the few percepts it returns (feet, ft/s). ``envs.active_perception`` reads them on request.

A sensor the road does not have (a traffic light on a highway) reads :data:`NONE_READING` for each
of its percepts, never an error. :data:`ROAD_SENSORS` lists the readers of the highway tasks;
``next_light`` and ``next_bend`` are named there (so configs and agents can use them on every road)
but have no highway reader. On the street (``pharos-street-active-v0``) the same names read the
street's percepts (:data:`STREET_SENSOR_PERCEPTS`, :data:`STREET_ROAD_SENSORS`); the highway's
``next_light``/``next_bend`` percept names (``light_distance``, ...) are pharos-multilane-active-v0's
as first released, kept so that its observations stay bit for bit.
"""

from __future__ import annotations

NONE_READING = -1000.0
"""The reading of a percept that was not requested this decision, or that the road cannot sense.
Below every percept's range (closing speeds reach -131 ft/s), so a discretiser gives it a bin of its own."""

SENSOR_PERCEPTS: dict[str, tuple[str, ...]] = {
    "ahead_own_lane": ("gap_ahead", "closing_speed"),
    "ahead_left": ("gap_ahead_left",),
    "behind_left": ("gap_behind_left",),
    "ahead_right": ("gap_ahead_right",),
    "behind_right": ("gap_behind_right",),
    "next_light": ("light_distance", "light_red"),
    "next_bend": ("bend_distance", "bend_radius"),
}
"""Every sensor name and the percepts it returns, in observation order. Lane gaps as the passive
percepts (``envs.percepts``): bumper to bumper, the sensor range when nothing is in range, 0 for a
lane that does not exist. ``light_distance`` (ft), ``light_red`` (0/1), ``bend_distance`` (ft),
``bend_radius`` (ft): named before the streets existed, and kept for pharos-multilane-active-v0, where
they read NONE_READING; the street reads :data:`STREET_SENSOR_PERCEPTS`."""

STREET_PERCEPT_BOUNDS: dict[str, tuple[float, float]] = {
    "light_distance": (0.0, 1e6),
    "light_red": (0.0, 1.0),
    "bend_distance": (0.0, 1e6),
    "bend_radius": (0.0, 1e6),
}
"""Box bounds of the highway's ``next_light``/``next_bend`` percepts (the highway has none of them: they
read NONE_READING). The street's percepts have their own (``envs.street.task.StreetPercepts``)."""

ROAD_SENSORS = ("ahead_own_lane", "ahead_left", "behind_left", "ahead_right", "behind_right")
"""The sensors a Pharos/R highway can read (the rest read NONE_READING there)."""

PROPRIOCEPTION = ("speed", "lane_index", "lane_change_active")
"""Read at every decision without a request: the robot's own speed, lane and steering (its
instruments, not a look at the road)."""

STREET_SENSOR_PERCEPTS: dict[str, tuple[str, ...]] = {
    **{name: SENSOR_PERCEPTS[name] for name in ROAD_SENSORS},
    "next_light": ("distance_to_stop_line", "stop_line_kind", "light_state", "light_time"),
    "next_bend": ("distance_to_bend", "bend_advisory_speed"),
    "speed_limit": ("speed_limit",),
}
"""The sensors of ``pharos-street-active-v0``, each returning pharos-street-v0's percepts of the same
names (``envs.street.task.StreetPercepts``): ``next_light`` the next stop line within the sensor range
(a light's or a stop sign's: its distance, kind, light state and time in that state), ``next_bend``
the next bend (distance, advisory speed), ``speed_limit`` the limit where the robot is (a look at the
last sign). The four lane-side sensors are named so a config can list them, and read NONE_READING:
the street has one lane."""

STREET_ROAD_SENSORS = ("ahead_own_lane", "next_light", "next_bend", "speed_limit")
"""The sensors a street can read."""

STREET_PROPRIOCEPTION = ("speed",)
"""Read at every decision on the street: the speedometer (the robot has no lane to change)."""
