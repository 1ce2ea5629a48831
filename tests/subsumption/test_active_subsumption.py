"""A subsumption stack on the active-perception env: each module makes its own requests, an
inapplicable one none."""

import gymnasium as gym
import numpy as np

import envs  # noqa: F401
from envs.sensors import NONE_READING
from lab.experiments.active_perception.requests import ActiveStackDriver, ModuleRequests
from subsumption.stack import SubsumptionStack

SIDES = ["ahead_left", "behind_left", "ahead_right", "behind_right"]


def setup():
    env = gym.make("pharos-multilane-active-v0", config={"active_perception": {"max_requests": 5}})
    stack = SubsumptionStack(
        gym.make("pharos-multilane-v1"), seed=0
    )  # the default stack (configs/multilane_subsumption.yaml)
    u = env.unwrapped
    return env, stack, ModuleRequests(stack.modules, stack.percept_names, u.percept_names, u.sensor_names)


def observation(env, **readings):
    names = env.unwrapped.percept_names
    obs = np.full(len(names), NONE_READING, dtype=np.float32)
    base = {"speed": 50.0, "lane_index": 1.0, "lane_change_active": 0.0, "requests_made": 0.0, **readings}
    for name, value in base.items():
        obs[names.index(name)] = value
    return obs


def test_the_plan_reads_what_each_module_needs():
    _env, stack, requests = setup()
    assert [m.name for m in stack.modules] == ["lane_change", "acceleration"]
    # lane change: its condition reads gap_ahead; its percepts need the four side sensors
    assert requests.plan[0] == (["ahead_own_lane"], ["ahead_own_lane", *SIDES])
    assert requests.plan[1] == ([], ["ahead_own_lane"])  # acceleration: always; speed is proprioception


def test_an_inapplicable_lane_change_module_makes_no_requests():
    env, _stack, requests = setup()
    assert requests.next_request(observation(env)) == "ahead_own_lane"  # first: is it applicable?
    assert requests.next_request(observation(env, gap_ahead=500.0)) is None  # free road: nothing more
    close = {"gap_ahead": 150.0}
    asked = []
    while (sensor := requests.next_request(observation(env, **close))) is not None:
        asked.append(sensor)
        close.update({p: 300.0 for p in env.unwrapped.request_percepts[env.unwrapped.request_action(sensor)]})
    assert asked == SIDES


def test_the_driver_looks_to_the_sides_only_behind_a_close_car_on_a_real_lap():
    env, stack, _ = setup()
    driver = ActiveStackDriver(stack, env)
    obs, _ = env.reset(seed=0)
    gap_dim = env.unwrapped.percept_names.index("gap_ahead")
    decisions = {"close": 0, "free": 0}
    gap = None
    for _ in range(400):
        action, _ = driver.predict(obs)
        obs, _, terminated, truncated, info = env.step(int(action))
        if info["request"] == "ahead_own_lane":
            gap = float(obs[gap_dim])
        if info["request"] is None:
            expected = ["ahead_own_lane"] if gap >= 200 else ["ahead_own_lane", *SIDES]
            assert info["requests"] == expected and "too_many_requests" not in info["filtered"]
            decisions["close" if gap < 200 else "free"] += 1
        if terminated or truncated:
            break
    assert decisions["free"] > 0 and decisions["close"] > 0
