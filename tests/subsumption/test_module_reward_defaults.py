"""The subsumption reward defaults are the env's default weights, derived, and still the committed values."""

from envs.env_config import AccelConfig, MultilaneConfig, PharosConfig
from subsumption.module_rewards import ModuleRewardConfig
from subsumption.stack_config import DEFAULT_LAYERS, STEP_AT_LIMIT_PROGRESS_REWARD, StackConfig


def test_module_reward_defaults_are_the_env_model_defaults():
    default = ModuleRewardConfig()
    for model in (PharosConfig, AccelConfig, MultilaneConfig):
        env = model()
        assert (default.progress, default.speed_limit, default.collision) == (
            env.progress_reward,
            env.speed_limit_reward,
            env.collision_reward,
        )


def test_the_lane_change_constant_is_minus_one_decision_of_progress_at_the_limit():
    env = PharosConfig()
    assert STEP_AT_LIMIT_PROGRESS_REWARD == env.progress_reward * env.speed_limit_ftps / env.policy_frequency


def test_the_default_stack_rewards_are_bit_for_bit_the_committed_ones():
    # The values the committed comparisons (results/) were made with, written out once more here.
    committed = [
        {
            "progress": 0.01,
            "speed_limit": 0.0,
            "collision": -10.0,
            "longitudinal_filter": 0.0,
            "lateral_filter": 1.0,
            "constant": -0.33,
        },
        {
            "progress": 0.01,
            "speed_limit": -2.0,
            "collision": -10.0,
            "longitudinal_filter": 1.0,
            "lateral_filter": 0.0,
            "constant": 0.0,
        },
    ]
    for layer, reward in zip(DEFAULT_LAYERS, committed, strict=True):
        assert {k: v.hex() for k, v in layer["reward"].items()} == {k: v.hex() for k, v in reward.items()}
    # violation and bend_speed are read only on the streets, violation_committed only on pharos-street-v1:
    # elsewhere they add nothing
    street_terms = {"violation": -5.0, "bend_speed": -2.0, "violation_committed": -5.0}
    assert [layer.reward.model_dump() for layer in StackConfig().layers] == [
        {**reward, **street_terms} for reward in committed
    ]
    assert ModuleRewardConfig().model_dump() == {
        "progress": 0.01,
        "speed_limit": -2.0,
        "collision": -10.0,
        "longitudinal_filter": 1.0,
        "lateral_filter": 1.0,
        "constant": 0.0,
        **street_terms,
    }
