"""ActiveIcarus: Q-values for looking and driving, and Lion-style suppression of aliased states, on known answers."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium import spaces

import envs  # noqa: F401
from icarus.active_agent import ActiveIcarus

NONE = -1000.0
LEFT, RIGHT, LOOK = 0, 1, 2


class AliasedCueWorld(gym.Env):
    """A hidden bit b per episode. Without a look the robot sees "none" (one internal state for both
    b = 0 and b = 1: aliased); LOOK (cost 0.1) reads the cue b. LEFT is right when b = 0, RIGHT when
    b = 1: +1, else -1, and the episode ends. One look per decision (max_requests 1)."""

    percept_names = ("cue", "requests_made")
    perceptual_actions = (LOOK,)
    request_percepts = {LOOK: ("cue",)}
    none_reading = NONE
    max_requests = 1
    default_discretizer = {"cue": [NONE, -0.5, 0.5, 1.5]}  # bins: none, 0, 1

    def __init__(self):
        self.observation_space = spaces.Box(np.array([NONE, 0.0], np.float32), np.array([1.0, 1.0], np.float32))
        self.action_space = spaces.Discrete(3)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        self.bit = int(self.np_random.integers(2))
        self.looked = False
        return self._obs(), {}

    def _obs(self):
        return np.array([self.bit if self.looked else NONE, 1.0 if self.looked else 0.0], np.float32)

    def step(self, action):
        if action == LOOK:
            self.looked = True
            return self._obs(), -0.1, False, False, {}
        return self._obs(), 1.0 if action == self.bit else -1.0, True, False, {}


UNSEEN = np.array([NONE, 0.0], np.float32)
SAW_0 = np.array([0.0, 1.0], np.float32)


def agent(**kw):
    return ActiveIcarus(AliasedCueWorld(), alpha=0.5, gamma=0.9, epsilon=0.0, planning="none", seed=0, **kw)


def test_an_inconsistent_state_is_suppressed_and_the_agent_looks_again():
    a = agent()
    assert a.perceptual_actions == (LOOK,) and a.interface.state(UNSEEN) == 0
    # "none" + LEFT: +1 (b was 0). Q = 0 + 0.5 (1 - 0) = 0.5; first try: nothing to contradict
    assert a.observe(UNSEEN, LEFT, 1.0, UNSEEN, True, False) == 1
    assert a.q_table.row(0) == [0.5, 0.0, 0.0] and a.suppressed == set()
    # again, but b was 1: -1. A different outcome and error -1 - 0.5 = -1.5 < -1: inconsistent
    a.observe(UNSEEN, LEFT, -1.0, UNSEEN, True, False)
    assert a.q_table.row(0) == [0.5 + 0.5 * (-1.0 - 0.5), 0.0, 0.0] == [-0.25, 0.0, 0.0]
    assert a.suppressed == {0} and a.inconsistencies == {0: 1}
    # greedy would be RIGHT (0 > -0.25, ties to the lowest index); suppressed, it may only look
    assert a.allowed_actions(UNSEEN, 0) == [LOOK]
    a.policy.epsilon = 1.0  # exploring too
    assert {int(a.act(UNSEEN)[0]) for _ in range(50)} == {LOOK}
    assert a.predict(UNSEEN, deterministic=True)[0] == LOOK
    # after the look the state is the cue's, not suppressed: all actions again
    assert a.allowed_actions(SAW_0, a.interface.state(SAW_0)) is None


def test_without_suppression_the_same_updates_leave_the_agent_acting_on_the_aliased_state():
    a = agent(aliasing="none")
    a.observe(UNSEEN, LEFT, 1.0, UNSEEN, True, False)
    a.observe(UNSEEN, LEFT, -1.0, UNSEEN, True, False)
    assert a.q_table.row(0) == [-0.25, 0.0, 0.0] and a.suppressed == set()
    assert a.predict(UNSEEN, deterministic=True)[0] == RIGHT


def test_a_small_drop_or_the_same_outcome_is_not_an_inconsistency():
    a = agent()
    a.observe(UNSEEN, LEFT, 1.0, UNSEEN, True, False)
    a.observe(UNSEEN, LEFT, 1.0, UNSEEN, True, False)  # same outcome
    a.observe(UNSEEN, RIGHT, 0.2, UNSEEN, True, False)
    a.observe(UNSEEN, RIGHT, -0.5, UNSEEN, True, False)  # different, but error -0.6 is above -1
    assert a.suppressed == set()
    a.observe(UNSEEN, LOOK, -0.1, SAW_0, False, False)
    a.observe(UNSEEN, LOOK, -5.0, SAW_0, False, False)  # requests are never judged: they only look
    assert a.suppressed == set()


def test_it_learns_to_look_then_act_on_the_cue():
    a = ActiveIcarus(AliasedCueWorld(), alpha=0.5, gamma=0.9, epsilon=0.1, seed=1)
    a.learn(2000)
    assert a.predict(UNSEEN, deterministic=True)[0] == LOOK
    assert a.predict(SAW_0, deterministic=True)[0] == LEFT
    assert a.predict(np.array([1.0, 1.0], np.float32), deterministic=True)[0] == RIGHT
    # Q(none, LOOK) = -0.1 + 0.9 x 1: the value of looking, learned
    assert a.q_table.row(0)[LOOK] == pytest.approx(0.8, abs=0.01)


def test_save_and_load_keep_the_suppressed_states(tmp_path):
    a = agent()
    a.observe(UNSEEN, LEFT, 1.0, UNSEEN, True, False)
    a.observe(UNSEEN, LEFT, -1.0, UNSEEN, True, False)
    a.save(tmp_path / "a.npz")
    b = ActiveIcarus.load(tmp_path / "a.npz")
    assert b.suppressed == {0} and b.inconsistencies == {0: 1} and b.aliasing == "suppress"
    assert b.predict(UNSEEN, deterministic=True)[0] == LOOK
    assert b.q_table.row(0) == [-0.25, 0.0, 0.0]


def test_bad_hyperparameters_and_a_passive_env_are_one_line_errors():
    with pytest.raises(ValueError, match="aliasing must be one of 'suppress', 'none', got 'lion'"):
        agent(aliasing="lion")
    with pytest.raises(ValueError, match="aliasing_threshold must be >= 0, got -1"):
        agent(aliasing_threshold=-1)
    with pytest.raises(ValueError, match="needs an active-perception env"):
        ActiveIcarus(gym.make("pharos-multilane-v1"))


def test_drives_the_active_multilane_task_and_is_deterministic():
    def run():
        a = ActiveIcarus(gym.make("pharos-multilane-active-v0"), alpha=0.5, seed=3)
        a.learn(300)
        return a.q_table.to_array(), sorted(a.suppressed)

    (q1, s1), (q2, s2) = run(), run()
    assert np.array_equal(q1, q2) and s1 == s2
    assert q1[:, 21:].any()  # the requests were learned


def test_predict_applies_bias_from_past_experience():
    # SAW_1 known, its best action RIGHT (0 + 0.5 (1 - 0) = 0.5); SAW_0 never tried: with bias,
    # predict after SAW_1 takes RIGHT, the previous state's best; without a previous state the
    # lowest tie, LEFT. (ActiveIcarus' own predict used to drop the previous state.)
    a = agent(bias_from_past_experience=True)
    saw_1 = np.array([1.0, 1.0], np.float32)
    a.observe(saw_1, RIGHT, 1.0, saw_1, True, False)
    previous = a.interface.state(saw_1)
    action, state = a.predict(SAW_0, state=np.array([previous]), deterministic=True)
    assert action == RIGHT and state.tolist() == [a.interface.state(SAW_0)]
    assert a.predict(SAW_0, deterministic=True)[0] == LEFT
    batch, states = a.predict(np.stack([SAW_0, SAW_0]), state=np.array([previous, -1]), deterministic=True)
    assert batch.tolist() == [RIGHT, LEFT] and states.tolist() == [a.interface.state(SAW_0)] * 2


def test_suppression_also_holds_for_a_batch_and_with_bias():
    a = agent(bias_from_past_experience=True)
    a.observe(UNSEEN, LEFT, 1.0, UNSEEN, True, False)
    a.observe(UNSEEN, LEFT, -1.0, UNSEEN, True, False)  # state 0 suppressed (as above)
    # UNSEEN may only look; SAW_0 (unknown) borrows state 0's best: RIGHT and LOOK tie at 0 above
    # LEFT's -0.25, the lowest index is RIGHT.
    actions, _ = a.predict(np.stack([UNSEEN, SAW_0]), state=np.array([0, 0]), deterministic=True)
    assert actions.tolist() == [LOOK, RIGHT]


def test_active_icarus_acts_and_predicts_through_icarus_with_only_its_own_keywords():
    from icarus import Icarus

    assert ActiveIcarus.act is Icarus.act and ActiveIcarus.predict is Icarus.predict
    a = agent(initial_q=0.5, untried_actions="avoid", learning_rate_schedule="one_over_n", aliasing_count=2)
    assert (a.initial_q, a.untried_actions, a.learning_rate_schedule, a.aliasing_count) == (
        0.5,
        "avoid",
        "one_over_n",
        2,
    )
    with pytest.raises(ValueError) as error:
        ActiveIcarus(None)
    assert str(error.value) == (
        "ActiveIcarus needs an environment; to use a saved agent without one, call ActiveIcarus.load(path)"
    )


def test_the_suppressed_states_are_parameters():
    a = agent()
    a.observe(UNSEEN, LEFT, 1.0, UNSEEN, True, False)
    a.observe(UNSEEN, LEFT, -1.0, UNSEEN, True, False)  # state 0 suppressed (as above)
    params = a.get_parameters()
    assert params["suppressed"].tolist() == [0]
    assert (params["inconsistent_states"].tolist(), params["inconsistent_counts"].tolist()) == ([0], [1])
    b = agent()
    b.set_parameters(params)
    assert b.suppressed == {0} and b.inconsistencies == {0: 1} and b.q_table.row(0) == [-0.25, 0.0, 0.0]
    assert b.predict(UNSEEN, deterministic=True)[0] == LOOK
    with pytest.raises(ValueError) as error:
        agent().set_parameters({"suppressed": params["suppressed"]}, exact_match=False)
    assert str(error.value) == "parameter 'inconsistent_counts' missing: the ActiveIcarus arrays go together"
