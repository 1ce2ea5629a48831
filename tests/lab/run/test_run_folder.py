"""RunFolder owns the files of a run: names, checkpoint discovery, and the cut of the logs on resume."""

from pathlib import Path

import pytest

from lab.run.run_folder import RunFolder

TRAJECTORY_HEADER = "step,lap,cumulative_distance_ft,terminated,truncated\n"
MONITOR_HEAD = '#{"t_start": 0.0, "env_id": "x"}\nr,l,t\n'


def trajectory(rows):
    """Rows of (step, lap, distance, done) as trajectory.csv text."""
    return TRAJECTORY_HEADER + "".join(f"{s},{lap},{d},0,{int(done)}\n" for s, lap, d, done in rows)


def test_names_and_checkpoint_discovery(tmp_path):
    run = RunFolder(tmp_path / "run")
    assert run.model(".npz") == tmp_path / "run" / "model.npz"
    assert run.checkpoint(500, ".zip") == tmp_path / "run" / "checkpoints" / "model_500_steps.zip"
    assert run.latest_checkpoint(".npz") is None and run.newest_model(".npz") is None
    run.checkpoints.mkdir(parents=True)
    for steps in (500, 1500, 1000):
        run.checkpoint(steps, ".npz").write_bytes(b"x")
    (run.checkpoints / "model_junk_steps.npz").write_bytes(b"x")
    assert run.latest_checkpoint(".npz") == (1500, run.checkpoint(1500, ".npz"))
    assert run.newest_model(".npz") == run.checkpoint(1500, ".npz")
    run.model(".npz").write_bytes(b"x")
    assert run.newest_model(".npz") == run.model(".npz")


def test_create_refuses_a_folder_with_files(tmp_path):
    run = RunFolder(tmp_path / "run")
    run.create("name: x\n")
    assert run.is_run() and run.config.read_text().endswith("\nname: x\n")
    with pytest.raises(FileExistsError, match="already exists and is not empty"):
        run.create("name: y\n")


def test_truncate_keeps_one_monitor_row_per_finished_lap_after_repeated_resumes(tmp_path):
    """Two resumes that each abandon a partial lap: monitor.csv and trajectory.csv still agree.

    Laps: 0 finishes at step 3; lap 1 is abandoned at step 5 by a kill after the checkpoint at 4;
    lap 2 (resumed) finishes at step 7; lap 3 is abandoned after the checkpoint at 8.
    """
    run = RunFolder(tmp_path)
    run.trajectory.write_text(
        trajectory(
            [
                (1, 0, 10.0, False),
                (2, 0, 20.0, False),
                (3, 0, 30.0, True),
                (4, 1, 40.0, False),  # checkpoint at 4, kill after 5
                (5, 1, 50.0, False),
            ]
        )
    )
    run.monitor.write_text(MONITOR_HEAD + "1.0,3,0.1\n")
    state = run.truncate_to_step(4)
    assert (state.step, state.lap, state.completed_laps, state.cumulative_distance_ft) == (4, 2, 1, 40.0)
    assert run.trajectory.read_text().splitlines()[-1] == "4,1,40.0,0,0"
    # The resumed run drives lap 2 to its end, then lap 3 until the next kill.
    with run.trajectory.open("a") as handle:
        handle.write("5,2,50.0,0,0\n6,2,60.0,0,0\n7,2,70.0,0,1\n8,3,80.0,0,0\n9,3,90.0,0,0\n10,3,10")
    with run.monitor.open("a") as handle:
        handle.write("2.0,3,0.2\n")
    state = run.truncate_to_step(8)
    assert (state.lap, state.completed_laps) == (4, 2)
    monitor_rows = run.monitor.read_text().splitlines()[2:]
    assert monitor_rows == ["1.0,3,0.1", "2.0,3,0.2"]  # one per finished lap (laps 0 and 2)
    discarded = run.discarded / "trajectory-after-step-8.csv"
    assert discarded.read_text().splitlines() == [
        "step,lap,cumulative_distance_ft,terminated,truncated",
        "9,3,90.0,0,0",
        "10,3,10",
    ]
    assert (run.discarded / "trajectory-after-step-4.csv").read_text().splitlines()[1:] == ["5,1,50.0,0,0"]


def test_truncate_moves_extra_monitor_rows_aside(tmp_path):
    run = RunFolder(tmp_path)
    run.trajectory.write_text(trajectory([(1, 0, 10.0, True), (2, 1, 20.0, False)]))
    run.monitor.write_text(MONITOR_HEAD + "1.0,1,0.1\n5.0,9,0.9\n")  # the second lap ended after the checkpoint
    run.truncate_to_step(2)
    assert run.monitor.read_text() == MONITOR_HEAD + "1.0,1,0.1\n"
    assert (run.discarded / "monitor-after-step-2.csv").read_text() == "r,l,t\n5.0,9,0.9\n"


def test_no_temporary_files_are_left(tmp_path):
    run = RunFolder(tmp_path)
    run.trajectory.write_text(trajectory([(1, 0, 10.0, False), (2, 0, 20.0, False)]))
    run.truncate_to_step(1)
    assert sorted(p.name for p in Path(tmp_path).rglob("*") if p.is_file()) == [
        "trajectory-after-step-1.csv",
        "trajectory.csv",
    ]
