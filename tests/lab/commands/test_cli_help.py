"""Every command's help reads as written: no doubled percent signs, examples that name real files and keys."""

import pytest

from lab.cli import COMMANDS, main


@pytest.mark.parametrize("command", sorted(COMMANDS))
def test_help_has_no_literal_escapes_and_runs(command, capsys):
    with pytest.raises(SystemExit) as exit_:
        main([command, "--help"])
    assert exit_.value.code == 0
    text = capsys.readouterr().out
    assert "%%" not in text and "%(" not in text
    assert "steps.icarus" not in text  # model files are .npz (Icarus), .zip, .json; never .icarus


def test_serve_env_example_config_is_a_real_key():
    import gymnasium as gym

    import envs  # noqa: F401

    gym.make("pharos-multilane-v0", config={"lanes_count": 2}).close()  # the key the help's example sets
