"""A board this process starts publishes its pty link at a path the user names (`sim_link_path`,
`--link`): it may replace a link a board left there, never someone's file (a red-team run lost a
file this way: replaced by the symlink, then removed at stop)."""

from __future__ import annotations

import gc
import os
from pathlib import Path

import pytest

from octogripper_ros.driver_settings import driver_settings
from octogripper_ros.emulated.runner import EmulatedBoard
from octogripper_ros.link import LOCK_SUFFIX, link_path_problem
from octogripper_ros.settings import SettingsError
from octogripper_ros.sim.factory import SimSettings, board_runner


def someones(path: Path) -> Path:
    path.write_text("precious data")
    return path


@pytest.mark.parametrize("taken", ["", ".new", LOCK_SUFFIX])
def test_a_file_at_the_link_its_temporary_or_its_lock_is_refused_and_kept(
    tmp_path: Path, taken: str
) -> None:
    link = tmp_path / "board"
    file = someones(Path(str(link) + taken))
    with pytest.raises(SettingsError) as refused:
        driver_settings({"port": "sim", "sim_link_path": str(link)})
    assert str(refused.value).startswith("parameter 'sim_link_path': ")
    assert str(file) in str(refused.value)
    with pytest.raises(ValueError, match="not a link a board left"):
        board_runner(SimSettings(link_path=str(link)))
    with pytest.raises(ValueError, match="not a link a board left"):
        EmulatedBoard(link_path=link).start()
    gc.collect()  # a runner's clean-up at exit must not take the file either
    assert file.read_text() == "precious data"


def test_a_file_that_appears_at_the_link_while_it_is_served_is_left_at_stop(
    tmp_path: Path,
) -> None:
    link = tmp_path / "board"
    with board_runner(SimSettings(link_path=str(link))):
        os.unlink(link)
        someones(link)
    assert link.read_text() == "precious data"


def test_a_directory_at_the_link_is_refused(tmp_path: Path) -> None:
    assert "not a link a board left" in link_path_problem(tmp_path)


def test_a_link_a_board_left_is_replaced_and_removed_at_stop(tmp_path: Path) -> None:
    link = tmp_path / "board"
    os.symlink("/dev/pts/nosuch", link)  # what a killed board leaves
    Path(str(link) + LOCK_SUFFIX).touch()
    assert link_path_problem(link) == ""
    assert driver_settings({"port": "sim", "sim_link_path": str(link)}).boards
    with board_runner(SimSettings(link_path=str(link))) as runner:
        assert os.readlink(link) == runner.slave_name
    assert not os.path.lexists(link)


def test_a_path_with_nothing_there_is_fine(tmp_path: Path) -> None:
    assert link_path_problem(tmp_path / "new" / "board") == ""
