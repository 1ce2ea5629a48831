"""The stack learns to overtake; `icarus train` / `evaluate` / `--resume` on a stack run."""

import json

import gymnasium as gym
import numpy as np

import envs  # noqa: F401
from envs.units import FT_PER_M
from lab.cli import main
from lab.measure.evaluation import run_episode
from lab.run.trajectory_log import read_trajectory
from subsumption.stack import SubsumptionStack

#: two lanes, one zombie at 40 ft/s 300 ft ahead in the robot's (right) lane; the left lane is free
ONE_SLOW_ZOMBIE = {"lanes_count": 2, "zombies": {"count": 1, "first_position_ft": 300.0, "desired_speeds_ftps": [40.0]}}
ZOMBIE_SPEED = 40.0


def greedy_lap(stack):
    env = gym.make("pharos-multilane-v0", config=ONE_SLOW_ZOMBIE)
    obs, info = env.reset(seed=0)
    state, done, rows = None, False, []
    while not done:
        action, state = stack.predict(obs, state=state, deterministic=True)
        obs, _, terminated, truncated, info = env.step(action)
        done = terminated or truncated
        zombie = env.unwrapped.road.vehicles[1]
        rows.append((info["lane"], info["speed_ftps"], info["position_ft"], float(zombie.position[0]) * FT_PER_M))
    lanes, speeds, robot, zombie = map(np.array, zip(*rows))
    return lanes, speeds, robot, zombie, info


def test_after_learning_the_stack_changes_lane_and_overtakes_the_slow_zombie():
    env = gym.make("pharos-multilane-v0", config=ONE_SLOW_ZOMBIE)
    stack = SubsumptionStack(env, {}, seed=0)
    lanes, *_ = greedy_lap(stack)
    assert set(lanes.tolist()) == {1}  # untrained: greedy ties go to "keep"; it never leaves its lane

    stack.learn(3000)
    lanes, speeds, robot, zombie, info = greedy_lap(stack)
    assert not info["crashed"] and robot[-1] >= 3500  # a full lap
    change = int(np.flatnonzero(lanes != 1)[0])
    assert zombie[change] > robot[change]  # it changed lanes while behind the zombie
    passed = int(np.flatnonzero(robot > zombie)[0])
    assert passed > change and lanes[passed] == 0  # and passed it in the other lane
    assert speeds[passed:].min() > ZOMBIE_SPEED  # faster than the zombie from then on
    assert speeds[-1] >= 60.0  # back near the limit
    assert stack.wins[0] > 0  # the lane-change module drove


CONFIG = """\
name: stackrun
env: {id: pharos-multilane-v0, config: {}}
agent: {algorithm: subsumption}
budget: {timesteps: 600}
seed: 7
evaluation: {interval: 300, episodes: 1}
output: {checkpoint_interval: 200, plot: true}
"""


def test_train_evaluate_and_resume_a_stack_run_from_the_command_line(tmp_path):
    path = tmp_path / "stack.yaml"
    path.write_text(CONFIG)
    run = tmp_path / "run"
    assert main(["train", str(path), "--out", str(run), "--no-progress"]) == 0
    assert {"model.zip", "config.yaml", "trajectory.csv", "evaluations.npz", "speed_vs_distance.png"} <= {
        p.name for p in run.iterdir()
    }
    assert sorted(p.name for p in (run / "checkpoints").iterdir()) == [
        "model_200_steps.zip",
        "model_400_steps.zip",
        "model_600_steps.zip",
    ]
    full = SubsumptionStack.load(run / "model.zip")
    assert full.num_timesteps == 600 and full.wins[1] == 600  # the acceleration module drove every step

    assert main(["evaluate", str(run), "--episodes", "1"]) == 0
    report = json.loads((run / "evaluation.json").read_text())
    assert report["model"] == str(run / "model.zip")
    mine = run_episode(full, gym.make("pharos-multilane-v0"), seed=0, deterministic=True)
    assert report["episodes"][0]["steps"] == mine.steps
    assert report["episodes"][0]["episode_return"] == mine.episode_return

    # Lose the last checkpoint and the final model, then resume from step 400.
    (run / "checkpoints" / "model_600_steps.zip").unlink()
    (run / "model.zip").unlink()
    assert main(["train", "--resume", str(run), "--no-progress"]) == 0
    assert read_trajectory(run)["step"].tolist() == list(range(1, 601))
    resumed = SubsumptionStack.load(run / "model.zip")
    assert resumed.num_timesteps == 600 and resumed.wins[1] == 600
    at_400 = SubsumptionStack.load(run / "checkpoints" / "model_400_steps.zip")
    assert sum(m.learner.num_timesteps for m in resumed.modules) - sum(
        m.learner.num_timesteps for m in at_400.modules
    ) == sum(resumed.wins) - sum(at_400.wins)  # learned from exactly the 200 steps it drove since

    assert main(["plot", str(run)]) == 0
