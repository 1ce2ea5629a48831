"""The README as a newcomer reads it: its commands are CI's, its code runs, its tables match the code.

Also the pages it sends readers to: their Python blocks run, their relative links resolve, and no
user-facing text speaks the development history's vocabulary.
"""

import re
import shlex
import shutil
from pathlib import Path

import pytest

from envs import ENV_IDS
from lab.cli import COMMANDS, build_parser, main
from lab.run.algorithms import REGISTRY

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text(encoding="utf-8")

#: the two set-up commands, byte for byte (`.ci/run` runs the second)
MAIN_JOB = (
    "python3 -m venv .venv && . .venv/bin/activate && pip install torch==2.13.0 && pip install -e . "
    "&& icarus train configs/accel.yaml"
)
TEST_COMMAND = (
    "python3 -m venv .venv && . .venv/bin/activate && pip install torch==2.13.0 && "
    'pip install -e ".[dev]" && ruff check . && python -m pytest -n 2'
)
#: user-facing Markdown: the README and the docs (results pages included)
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]


def section(title: str) -> str:
    return README.split(f"\n## {title}\n", 1)[1].split("\n## ", 1)[0]


def python_blocks(text: str) -> list[str]:
    return re.findall(r"```python\n(.*?)```", text, flags=re.S)


def table_first_cells(text: str) -> list[str]:
    """The backticked first cells of a section's table rows (below the header)."""
    body = text.split("|---", 1)[1]
    return re.findall(r"^\| `([^`]+)`", body, flags=re.M)


def test_readme_fits_a_newcomers_reading():
    assert len(README.splitlines()) <= 250
    first_screen = "\n".join(README.splitlines()[:40])
    assert "![" in first_screen and "```bash" in first_screen  # a picture and the set-up on the first screen


def test_the_two_setup_commands_are_exactly_these_and_ci_reads_the_second():
    setup = section("Set up")
    commands = re.findall(r"```bash\n(.*?)```", setup, flags=re.S)
    assert commands == [MAIN_JOB + "\n", TEST_COMMAND + "\n"]
    assert "<!-- test-command -->\n```bash\n" + TEST_COMMAND + "\n```" in setup
    ci = (ROOT / ".ci/run").read_text()
    assert "<!-- test-command -->" in ci
    extracted = re.search(r"<!-- test-command -->\n```bash\n(.*?)\n```", README, flags=re.S)[1]
    assert extracted == TEST_COMMAND  # what .ci/run's awk extracts: the block after the marker


def test_the_torch_advice_names_the_cpu_wheel_index_outside_the_commands():
    setup = section("Set up")
    assert "pip install torch==2.13.0 --index-url https://download.pytorch.org/whl/cpu" in setup
    assert "download.pytorch.org" not in MAIN_JOB + TEST_COMMAND


def test_the_quick_start_python_block_runs_with_a_small_budget(tmp_path, monkeypatch, capsys):
    (block,) = python_blocks(section("Quick start"))
    assert "model.learn(total_timesteps=5_000)" in block
    monkeypatch.chdir(tmp_path)  # it saves a model
    exec(compile(block.replace("5_000", "600"), "README.md quick start", "exec"), {})
    assert (tmp_path / "icarus_accel.npz").is_file()
    assert re.fullmatch(r"lap time \d+\.\d s, crashed: (True|False)\n", capsys.readouterr().out)


def test_sb3s_getting_started_snippet_runs_with_icarus(tmp_path, monkeypatch):
    """The README's SB3 snippet (DQN replaced by Icarus, as SB3's getting-started page writes it)."""
    (block,) = python_blocks(section("From Stable-Baselines3"))
    assert 'Icarus("TabularPolicy", "pharos-accel-v0", verbose=1)' in block
    monkeypatch.chdir(tmp_path)
    namespace = {}
    exec(compile(block.replace("2_000", "300"), "README.md SB3 snippet", "exec"), namespace)
    assert (tmp_path / "icarus_accel.npz").is_file()
    assert namespace["q"].ndim == 2 and namespace["q"].shape[1] == 7


def test_the_quick_start_cli_path_trains_evaluates_and_plots(tmp_path, monkeypatch, capsys):
    """The quick start's commands as written (train on a 2-lap budget), from a folder holding the configs."""
    (block,) = re.findall(r"```bash\n(.*?)```", section("Quick start"), flags=re.S)
    lines = [shlex.split(line.split("#")[0]) for line in block.splitlines() if line.strip()]
    assert [words[:2] for words in lines] == [
        ["icarus", "train"],
        ["icarus", "evaluate"],
        ["icarus", "plot"],
        ["icarus", "compare"],
    ]
    assert "--video" in lines[1]
    monkeypatch.chdir(tmp_path)
    shutil.copytree(ROOT / "configs", tmp_path / "configs")
    assert main([*lines[0][1:], "--set", "budget.laps=2", "--no-progress"]) == 0
    assert main(lines[1][1:]) == 0
    assert main(lines[2][1:]) == 0
    assert sorted(p.name for p in (tmp_path / "videos").iterdir()) == [f"video-episode-{k}.gif" for k in range(3)]
    assert (tmp_path / "runs" / "accel-0" / "speed_vs_distance.png").is_file()
    build_parser().parse_args(lines[3][1:])  # the comparison's options exist (not run here: minutes)


def test_the_environment_table_lists_every_registered_id():
    assert sorted(table_first_cells(section("Environments"))) == sorted(ENV_IDS)


def test_the_agent_table_lists_every_algorithm_and_its_config_files_exist():
    agents = section("Agents")
    assert sorted(table_first_cells(agents)) == sorted(REGISTRY)
    for row in agents.split("|---", 1)[1].splitlines()[1:]:
        if not row.startswith("|"):
            break
        files = re.findall(r"`((?:configs/)?[\w/*]+\.yaml)`", row)
        assert files, row
        for name in files:
            path = name if name.startswith("configs/") else f"configs/{name}"
            assert list(ROOT.glob(path)), f"{name} in the agent table: no such config"


def test_the_command_table_lists_every_subcommand_of_icarus_help():
    parser = build_parser()
    (subparsers,) = [a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction"]
    assert set(subparsers.choices) == set(COMMANDS)
    listed = [cell.split()[1] for cell in table_first_cells(section("Commands"))]
    assert sorted(listed) == sorted(subparsers.choices)
    assert "tune" in listed


def test_each_result_at_a_glance_has_its_command_and_a_link():
    lines = re.split(r"\n- ", section("Results at a glance"))[1:]
    assert len(lines) >= 5
    for line in lines:
        assert re.search(r"`(icarus|python) [^`]+`", line), line
        assert re.search(r"\]\(docs/results/\w+\.md\)", line), line


@pytest.mark.parametrize("page", PAGES, ids=lambda p: str(p.relative_to(ROOT)))
def test_relative_links_resolve(page):
    text = page.read_text(encoding="utf-8")
    targets = re.findall(r"\]\(([^)#\s]+)(?:#[^)]*)?\)", text)
    broken = [t for t in targets if "://" not in t and not (page.parent / t).exists()]
    assert not broken, f"{page.relative_to(ROOT)}: broken links {broken}"


def test_every_results_page_is_linked_from_the_readme():
    for page in sorted((ROOT / "docs" / "results").glob("*.md")):
        assert f"docs/results/{page.name}" in README, page.name


def test_results_pages_link_the_tables_rather_than_paste_them():
    for page in sorted((ROOT / "docs" / "results").glob("*.md")):
        text = page.read_text(encoding="utf-8")
        assert "\nTask pharos-" not in text, f"{page.name} pastes a table.md"
        assert "](../../results/" in text, f"{page.name} links no results"


#: development-history vocabulary that has no place in user-facing text
INTERNAL = re.compile(r"issue #?[0-9]|stop[- ][0-9]|session", flags=re.I)


def user_facing_texts():
    for page in PAGES:
        if page.name == "remote_protocol.md":  # a protocol session is the protocol's own term
            continue
        yield page, page.read_text(encoding="utf-8")
    for config in sorted((ROOT / "configs").rglob("*.y*ml")):
        comments = "\n".join(line for line in config.read_text().splitlines() if "#" in line)
        yield config, comments
    for table in sorted((ROOT / "results").rglob("*.md")):
        yield table, table.read_text(encoding="utf-8")
    parser = build_parser()
    (subparsers,) = [a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction"]
    for name, command in subparsers.choices.items():
        yield Path(f"icarus {name} --help"), command.format_help()


def test_no_internal_vocabulary_in_user_facing_text():
    found = [
        f"{where}: {line.strip()[:100]}"
        for where, text in user_facing_texts()
        for line in text.splitlines()
        if INTERNAL.search(line)
    ]
    assert not found, "\n".join(found)


#: pages whose examples need a running server and token file (docs/remote_protocol.md), not run here
NOT_RUN = {"remote_protocol.md"}


@pytest.mark.parametrize(
    "page",
    [p for p in PAGES if p.name not in NOT_RUN and p != ROOT / "README.md" and python_blocks(p.read_text())],
    ids=lambda p: str(p.relative_to(ROOT)),
)
def test_docs_python_examples_run(page, tmp_path, monkeypatch):
    """A page's blocks run in order in one namespace, as a reader pastes them."""
    monkeypatch.chdir(tmp_path)  # examples may save files
    namespace = {}
    for index, block in enumerate(python_blocks(page.read_text(encoding="utf-8"))):
        exec(compile(block, f"{page.name} python block {index}", "exec"), namespace)
