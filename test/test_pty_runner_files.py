"""The simulated board's files on disk: what a runner made goes when it stops, nothing else
(a launch's per-launch directory was left behind empty after every sim.launch.py)."""

from __future__ import annotations

from pathlib import Path

from helpers import sim_runner


def test_the_directories_a_runner_made_go_with_it(tmp_path: Path) -> None:
    link = tmp_path / "octogripper_sim" / "launch_1" / "board"
    with sim_runner(link_path=str(link)) as runner:
        assert runner.link_path.is_symlink()
    assert not (tmp_path / "octogripper_sim").exists()
    assert tmp_path.exists()  # there before: not the runner's to remove


def test_a_directory_another_board_still_uses_stays(tmp_path: Path) -> None:
    shared = tmp_path / "launch_1"
    with sim_runner(link_path=str(shared / "left")):
        with sim_runner(link_path=str(shared / "right")) as right:
            pass
        assert right.link_path.exists() is False and shared.is_dir()  # left's files are in it
    assert not shared.exists()


def test_a_runner_without_a_path_leaves_no_temporary_directory() -> None:
    with sim_runner() as runner:
        made = runner.link_path.parent
        assert made.is_dir()
    assert not made.exists()
