import pytest

from icarus_common.errors import ConfigError
from lab.run.yaml_io import load_yaml_file, load_yaml_text, parse_scalar


def test_scientific_notation_reads_as_numbers():
    data = load_yaml_text("a: 1e5\nb: 5e-4\nc: 1.5E+3\nd: .5\ne: 10\nf: 1_000\ng: '1e5'\n")
    assert data == {"a": 100000.0, "b": 0.0005, "c": 1500.0, "d": 0.5, "e": 10, "f": 1000, "g": "1e5"}
    assert isinstance(data["e"], int)


def test_set_values_follow_the_same_rules():
    assert parse_scalar("1e5") == 100000.0
    assert parse_scalar("true") is True
    assert parse_scalar("[256, 256]") == [256, 256]
    assert parse_scalar("fast") == "fast"


def test_bad_yaml_names_file_and_line(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text("agent:\n  alpha: [1, 2\n")
    with pytest.raises(ConfigError) as info:
        load_yaml_file(path)
    assert str(info.value).startswith(f"{path}: not valid YAML (line ")


def test_missing_file(tmp_path):
    with pytest.raises(ConfigError, match="no such file"):
        load_yaml_file(tmp_path / "nope.yaml")
