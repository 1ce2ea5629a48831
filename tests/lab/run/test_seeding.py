"""Run streams come from one SeedSequence tree per run: reproducible, and never shared."""

import numpy as np

from lab.run import seeding


def test_lap_seeds_are_reproducible_and_distinct_across_streams_laps_and_runs():
    seen = {}
    for run in range(20):
        for name in seeding.STREAMS:
            for lap, value in enumerate(seeding.lap_seeds(run, name, 30)):
                assert value not in seen, f"{(run, name, lap)} repeats {seen[value]}"
                seen[value] = (run, name, lap)
    assert seeding.lap_seeds(3, "evaluation", 5) == seeding.lap_seeds(3, "evaluation", 5)


def test_runner_streams_are_apart_from_an_agents_own_children():
    """Icarus spawns its generators from SeedSequence(seed): children 0, 1, 2 of the same tree."""
    agent_children = np.random.SeedSequence(7).spawn(3)
    agent_states = {tuple(c.generate_state(4)) for c in agent_children}
    runner_states = {tuple(seeding.stream(7, name).generate_state(4)) for name in seeding.STREAMS}
    assert not agent_states & runner_states and len(runner_states) == len(seeding.STREAMS)
    # The old offsets collided: run 0's final-evaluation seed was run 2_000_003's training seed.
    assert seeding.lap_seed(0, "final_evaluation", 0) != 2_000_003


def test_generators_replay():
    a, b = seeding.generator(4, "analysis"), seeding.generator(4, "analysis")
    np.testing.assert_array_equal(a.integers(0, 1000, 10), b.integers(0, 1000, 10))


def test_held_out_laps_are_never_the_run_seed_and_training_laps_replay():
    import gymnasium as gym

    import envs  # noqa: F401

    for s in range(1000):
        for name in seeding.HELD_OUT:
            assert s not in seeding.lap_seeds(s, name, 20)
    assert seeding.training_lap_seeds(7, 3) == [7, None, None] and seeding.training_lap_seeds(7, 0) == []
    # the training env: seeded once by the agent, driven, reset as laps end
    env = gym.make("pharos-multilane-v1")
    seen = [env.reset(seed=7)[1]["traffic"]]
    for _ in range(3):
        for _ in range(5):
            env.step(env.unwrapped.encode_command(20))
        seen.append(env.reset()[1]["traffic"])
    replay = gym.make("pharos-multilane-v1")
    assert [replay.reset(seed=k)[1]["traffic"] for k in seeding.training_lap_seeds(7, 4)] == seen
    held_out = [replay.reset(seed=k)[1]["traffic"] for k in seeding.lap_seeds(7, "final_evaluation", 20)]
    assert not any(lap == t for lap in held_out for t in seen)
