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


def test_serve_env_examples_make_real_envs():
    """Every ``--env-config`` example in serve-env's help makes its env (read from the help, not copied)."""
    import json
    import re
    import shlex

    import gymnasium as gym

    import envs  # noqa: F401
    from lab.commands.serve_env import EPILOG

    examples = [shlex.split(line.strip()) for line in EPILOG.splitlines() if "--env-config" in line]
    assert examples, "the help shows no --env-config example"
    for words in examples:
        env_id, config = words[2], json.loads(words[words.index("--env-config") + 1])
        assert re.fullmatch(r"pharos-[a-z]+-v\d", env_id), words
        gym.make(env_id, config=config).close()
