"""The optional safety shield (``filter.shield``, paper section 2: "If the effect of such command would
be catastrophic, then it must be filtered out"), against hand-computed cases. Decision interval 0.5 s,
hardest braking 20 ft/s^2, so stopping from v takes v^2 / 40 ft."""

import gymnasium as gym
import pytest

import envs  # noqa: F401
from envs.command_filter import (
    CROSS_GAP_UNSAFE,
    REAR_END_UNAVOIDABLE,
    RED_LIGHT_UNAVOIDABLE,
    SHIELD_REASONS,
    STOP_SIGN_UNAVOIDABLE,
    FilterResult,
    ShieldFacts,
    closest_gap_ft,
    cross_gap_unsafe,
    red_light_unavoidable,
    shield_command,
    shield_reason,
    stop_sign_margin_ft,
    stop_sign_unavoidable,
)
from envs.commands import ACCELERATIONS_FTPS2
from envs.units import ft_to_m
from icarus_common.errors import ConfigError

TOP = 131.25


def leader(gap, speed_ftps=40.0, leader_speed=0.0, braking=0.0):
    return ShieldFacts(
        speed_ftps, TOP, 0.5, leader_gap_ft=gap, leader_speed_ftps=leader_speed, leader_braking_ftps2=braking
    )


def test_plus_20_is_unsafe_and_0_is_safe_behind_a_stopped_car_70_ft_ahead():
    # 40 ft/s, +20 for 0.5 s: 40 x 0.5 + 20 x 0.25 / 2 = 22.5 ft, then 50 ft/s, stopping in 2500 / 40 = 62.5 ft:
    # 85 ft in all, 15 ft into the car. 0 ft/s^2: 20 ft, then 1600 / 40 = 40 ft: 60 ft, 10 ft to spare.
    facts = leader(70.0)
    assert closest_gap_ft(facts, 20.0) == pytest.approx(-15.0)
    assert closest_gap_ft(facts, 0.0) == pytest.approx(10.0)
    assert shield_reason(facts, 20.0) == REAR_END_UNAVOIDABLE and shield_reason(facts, 0.0) is None
    # +5: 20.625 ft, then 42.5 ft/s: 45.156 ft, 65.78 in all (safe); +10: 21.25 + 50.625 = 71.875 (unsafe).
    result = FilterResult(20.0, "keep")
    shield_command(result, facts, ACCELERATIONS_FTPS2, -1.0)
    assert (result.acceleration_ftps2, result.reasons, result.longitudinal_penalty) == (
        5.0,
        [REAR_END_UNAVOIDABLE],
        -1.0,
    )


def test_a_leader_at_its_speed_and_a_braking_leader():
    # Leader at 30 ft/s, 10 ft ahead, robot at 40: +20 -> 22.5 ft vs the leader's 15 ft: gap 2.5 ft, closing at
    # 20 ft/s, 400 / 40 = 10 ft more: -7.5 ft. 0 -> gap 5 ft, closing at 10: 100 / 40 = 2.5 ft: 2.5 ft left.
    assert closest_gap_ft(leader(10.0, leader_speed=30.0), 20.0) == pytest.approx(-7.5)
    assert closest_gap_ft(leader(10.0, leader_speed=30.0), 0.0) == pytest.approx(2.5)
    # If the leader may brake at 20 ft/s^2: it stops in 900 / 40 = 22.5 ft, so 10 + 22.5 - (20 + 40) = -27.5.
    assert closest_gap_ft(leader(10.0, leader_speed=30.0, braking=20.0), 0.0) == pytest.approx(-27.5)
    # Speeds cross inside the interval: at -20 from 40 ft/s behind a 35 ft/s leader they are equal at
    # t = 0.25 s, when the robot has closed 40 x 0.25 - 20 x 0.0625 / 2 - 35 x 0.25 = 0.625 ft: a 0.5 ft gap
    # goes to -0.125 ft there (and opens again by the interval's end).
    assert closest_gap_ft(leader(0.5, leader_speed=35.0), -20.0) == pytest.approx(-0.125)


def signal(line_ft, state, speed_ftps=40.0, yellow_left=0.0):
    return ShieldFacts(speed_ftps, TOP, 0.5, stop_line_ft=line_ft, light_state=state, yellow_left_s=yellow_left)


def test_red_light_after_the_command_a_stop_must_remain_possible():
    # Red 70 ft ahead at 40 ft/s: +20 needs 85 ft (above), 0 needs 60 ft.
    assert red_light_unavoidable(signal(70.0, "red"), 20.0)
    assert not red_light_unavoidable(signal(70.0, "red"), 0.0)
    assert not red_light_unavoidable(signal(70.0, "green"), 20.0)
    assert shield_reason(signal(70.0, "red"), 20.0) == RED_LIGHT_UNAVOIDABLE


def test_yellow_light_going_through_in_time_is_allowed():
    # Yellow 30 ft ahead at 40 ft/s, 1 s of yellow left. No stop is possible (0 ft/s^2 needs 60 ft).
    # +20 crosses within the interval: 30 = 40 t + 10 t^2 -> t = (-40 + sqrt(1600 + 1200)) / 20 = 0.6458 s > 0.5:
    # not within; after it 7.5 ft are left at 50 ft/s, at +20: 7.5 = 50 t + 10 t^2 -> t = 0.1458 s: arrival
    # 0.6458 s < 1 s: legal. -20 ends 12.5 ft short (17.5 ft travelled) at 30 ft/s, needing 22.5 ft to stop: it
    # cannot stop, and at +20 from 30 ft/s it covers 12.5 ft in (-30 + sqrt(900 + 500)) / 20 = 0.371 s:
    # arrival 0.871 s: legal.
    # With only 0.6 s of yellow left, -20 arrives too late and +20 (0.6458 s) too: both unavoidable.
    assert not red_light_unavoidable(signal(30.0, "yellow", yellow_left=1.0), 20.0)
    assert not red_light_unavoidable(signal(30.0, "yellow", yellow_left=1.0), -20.0)
    assert red_light_unavoidable(signal(30.0, "yellow", yellow_left=0.6), 20.0)
    assert red_light_unavoidable(signal(30.0, "yellow", yellow_left=0.6), -20.0)


def test_when_nothing_is_safe_the_hardest_braking_runs():
    facts = leader(10.0)  # 40 ft/s, a stopped car 10 ft ahead: even -20 (18.75 + 22.5 ft) hits it
    result = FilterResult(10.0, "keep")
    shield_command(result, facts, ACCELERATIONS_FTPS2, -1.0)
    assert (result.acceleration_ftps2, result.reasons) == (-20.0, [REAR_END_UNAVOIDABLE])
    braking = FilterResult(-20.0, "keep")
    shield_command(braking, facts, ACCELERATIONS_FTPS2, -1.0)
    assert (braking.acceleration_ftps2, braking.reasons, braking.longitudinal_penalty) == (-20.0, [], 0.0)


def behind_a_stopped_car(shield):
    """pharos-accel-v0 with one zombie parked 70 ft ahead of the robot's front, the robot at 40 ft/s."""
    filter_section = {"shield": True} if shield else {}
    env = gym.make("pharos-accel-v0", config={"zombies": {"count": 1}, "filter": filter_section})
    env.reset(seed=0)
    u = env.unwrapped
    robot, zombie = u.vehicle, u.road.vehicles[1]
    zombie.position[0] = robot.position[0] + robot.LENGTH / 2 + ft_to_m(70.0) + zombie.LENGTH / 2
    zombie.speed = zombie.target_speed = 0.0
    robot.speed = ft_to_m(40.0)
    return env


def test_the_env_shield_refuses_with_a_penalty_and_a_reason():
    env = behind_a_stopped_car(shield=True)
    _, _, _, _, info = env.step(env.unwrapped.encode_command(20.0, "keep"))
    assert info["filtered"] == ["rear_end_unavoidable"] and info["acceleration_ftps2"] == 5.0
    assert info["filter_penalties"] == {"longitudinal": -1.0, "lateral": 0.0}
    # Before any step (70 ft, 40 ft/s): -5 needs 19.375 + 37.5^2 / 40 = 54.5 ft, +5 65.8 ft, +10 71.9 ft:
    # the accepted commands are -20, -10, -5, 0 and +5, indices 0..4.
    fresh = behind_a_stopped_car(shield=True)
    assert fresh.unwrapped.get_available_actions() == [0, 1, 2, 3, 4]


def test_the_shield_is_off_by_default():
    env = behind_a_stopped_car(shield=False)
    assert env.unwrapped.settings.filter.shield is False
    _, _, _, _, info = env.step(env.unwrapped.encode_command(20.0, "keep"))
    assert info["filtered"] == [] and info["acceleration_ftps2"] == 20.0


@pytest.mark.parametrize("env_id", ["pharos-street-v0", "pharos-street-v1"])
def test_every_street_action_type_obeys_the_filter_keys(env_id):
    keys = {"shield": True, "shield_leader_braking_ftps2": 19.7, "shield_stop_signs": True}
    on = gym.make(env_id, config={"filter": keys}).unwrapped.action_type
    off = gym.make(env_id).unwrapped.action_type
    assert (on.shield, on.shield_leader_braking_ftps2, on.shield_stop_signs) == (True, 19.7, True)
    assert (off.shield, off.shield_leader_braking_ftps2, off.shield_stop_signs) == (False, 0.0, False)


# Stop signs (``filter.shield_stop_signs``) -----------------------------------------------------------


def stop_sign(line_ft, speed_ftps, stopped=False, gap_enough=True):
    return ShieldFacts(
        speed_ftps, TOP, 0.5, stop_sign_ft=line_ft, stop_sign_stopped=stopped, cross_gap_enough=gap_enough
    )


def test_before_an_unstopped_sign_a_stop_before_the_line_must_remain_possible():
    # 20 ft/s, 15 ft before the line: 0 ft/s^2 travels 10 ft, 5 ft left, 400 / 40 = 10 ft needed: refused.
    # -20: 10 - 2.5 = 7.5 ft at 10 ft/s, 2.5 ft needed of 7.5 left. -10: 8.75 ft at 15 ft/s, 5.625 of 6.25.
    # -5: 9.375 ft at 17.5 ft/s, 7.656 of 5.625: refused; +20: 12.5 ft at 30 ft/s: refused.
    facts = stop_sign(15.0, 20.0)
    assert stop_sign_margin_ft(facts, 0.0) == pytest.approx((10.0, -5.0))
    assert stop_sign_margin_ft(facts, -20.0) == pytest.approx((7.5, 5.0))
    assert stop_sign_margin_ft(facts, -10.0) == pytest.approx((8.75, 0.625))
    assert [a for a in ACCELERATIONS_FTPS2 if stop_sign_unavoidable(facts, a)] == [-5.0, 0.0, 5.0, 10.0, 20.0]
    assert shield_reason(facts, 0.0) == STOP_SIGN_UNAVOIDABLE and shield_reason(facts, -20.0) is None
    result = FilterResult(20.0, "keep")
    shield_command(result, facts, ACCELERATIONS_FTPS2, -1.0)
    assert (result.acceleration_ftps2, result.reasons, result.longitudinal_penalty) == (
        -10.0,
        [STOP_SIGN_UNAVOIDABLE],
        -1.0,
    )
    # 5 ft before at 20 ft/s even -20 (7.5 ft) crosses unstopped: nothing is safe, the hardest braking runs.
    assert stop_sign_unavoidable(stop_sign(5.0, 20.0), -20.0)
    late = FilterResult(0.0, "keep")
    shield_command(late, stop_sign(5.0, 20.0), ACCELERATIONS_FTPS2, -1.0)
    assert (late.acceleration_ftps2, late.reasons) == (-20.0, [STOP_SIGN_UNAVOIDABLE])


def test_once_stopped_the_sign_rule_is_met_and_only_the_cross_gap_counts():
    # Stopped 1 ft before the line at 0 ft/s: +20 (2.5 ft) passes the line; allowed with the gap enough.
    assert shield_reason(stop_sign(1.0, 0.0, stopped=True), 20.0) is None
    blocked = stop_sign(1.0, 0.0, stopped=True, gap_enough=False)
    # Without the gap: +5 travels 0.625 ft at 2.5 ft/s, stopping in 0.156 ft, 0.219 ft short of the line:
    # allowed; +10 travels 1.25 ft, over the line: refused. Holding (0, and -20 at standstill) travels 0.
    assert [a for a in ACCELERATIONS_FTPS2 if cross_gap_unsafe(blocked, a)] == [10.0, 20.0]
    result = FilterResult(20.0, "keep")
    shield_command(result, blocked, ACCELERATIONS_FTPS2, -1.0)
    assert (result.acceleration_ftps2, result.reasons) == (5.0, [CROSS_GAP_UNSAFE])
    # At the line itself (0 ft, 0 ft/s) only holding is allowed.
    at_line = stop_sign(0.0, 0.0, stopped=True, gap_enough=False)
    assert [a for a in ACCELERATIONS_FTPS2 if shield_reason(at_line, a) is None] == [-20.0, -10.0, -5.0, 0.0]
    # Moving after the stop, 24 ft/s 15 ft before the line: 0 ft/s^2 ends 3 ft short of the line (12 ft
    # travelled) but needs 576 / 40 = 14.4 ft to stop: refused without the gap (the start could no longer
    # be held back), allowed with it; the unstopped-sign rule no longer applies.
    moving = stop_sign(15.0, 24.0, stopped=True, gap_enough=False)
    assert stop_sign_margin_ft(moving, 0.0) == pytest.approx((12.0, -11.4))
    assert cross_gap_unsafe(moving, 0.0) and not stop_sign_unavoidable(moving, 0.0)
    assert shield_reason(stop_sign(15.0, 24.0, stopped=True), 0.0) is None


def test_without_a_stop_sign_ahead_the_stop_sign_rules_do_nothing():
    facts = ShieldFacts(20.0, TOP, 0.5)  # the defaults: every caller that predates the stop-sign fields
    assert (facts.stop_sign_ft, facts.stop_sign_stopped, facts.cross_gap_enough) == (None, False, True)
    assert not stop_sign_unavoidable(facts, 20.0) and not cross_gap_unsafe(facts, 20.0)
    assert SHIELD_REASONS[-2:] == (STOP_SIGN_UNAVOIDABLE, CROSS_GAP_UNSAFE)


def test_the_stop_sign_key_needs_the_shield():
    with pytest.raises(ConfigError) as error:
        gym.make("pharos-street-v1", config={"filter": {"shield_stop_signs": True}})
    assert str(error.value) == "filter.shield_stop_signs needs 'filter.shield: true'"


STRAIGHT = {"type": "straight", "length_ft": 300}
THREE_STOP_SIGNS = [STRAIGHT, {"type": "stop_sign"}, STRAIGHT, {"type": "stop_sign"}, STRAIGHT, {"type": "stop_sign"}]


def full_throttle_lap(env_id, filter_section, seed, **config):
    """Always +20 ft/s^2 on three stop signs (no zombies): (last info, stop-sign refusals, the rules)."""
    env = gym.make(
        env_id, config={"road": {"segments": THREE_STOP_SIGNS}, "traffic": None, "filter": filter_section, **config}
    )
    env.reset(seed=seed)
    refused = []
    while True:
        _, _, terminated, truncated, info = env.step(env.unwrapped.encode_command(20.0))
        refused += [r for r in info["filtered"] if r in (STOP_SIGN_UNAVOIDABLE, CROSS_GAP_UNSAFE)]
        if terminated or truncated:
            return env.unwrapped, info, refused


@pytest.mark.parametrize(
    ("env_id", "config"),
    [("pharos-street-v0", {}), ("pharos-street-v1", {"cross_traffic": {"flow_vph": 200}})],
)
def test_full_throttle_stops_at_every_stop_sign_with_the_stop_sign_shield(env_id, config):
    env, info, refused = full_throttle_lap(env_id, {"shield": True, "shield_stop_signs": True}, 0, **config)
    assert env.lap_completed(info) and not info["crashed"]
    assert info["violation_events"] == [] and env.road.rules.stopped_at == {1, 3, 5}
    assert STOP_SIGN_UNAVOIDABLE in refused
    if env_id == "pharos-street-v1":  # seed 0's cross traffic makes it wait for a gap at least once
        assert CROSS_GAP_UNSAFE in refused
    # shield: true alone covers signals and leaders, not stop signs: all three are run.
    env, info, refused = full_throttle_lap(env_id, {"shield": True}, 0, **config)
    assert [e["kind"] for e in info["violation_events"]] == ["stop_sign"] * 3 and refused == []
