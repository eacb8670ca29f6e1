"""Sources are cited by what they are: the paper by its title, or as "the paper" with the section
or figure (docs/REFERENCES.md lists it once), never by names that mean nothing inside this
repository: the file of facts the project was started from, or the nickname it had there."""

from __future__ import annotations

import os
import re
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TITLE = "Octopus Arm-Inspired Tapered Soft Actuators with Suckers for Improved Grasping"

# Spelled in pieces so that this file does not cite what it forbids.
_FILE_NAME = "paper" + r"[\s_-]?" + "facts"
_NICKNAME = "se" + "ed"
FORBIDDEN = re.compile(
    "|".join(
        [
            _FILE_NAME,
            # "the <nickname>", also across a line break inside a comment or docstring
            rf"\bthe[\s#*>]+{_NICKNAME}\b",
            rf"\b{_NICKNAME}'s\b",
            rf"\b{_NICKNAME}\s+(?:design|arm|actuator|gripper|paper|study)s?\b",
            rf"\({_NICKNAME}:",
        ]
    ),
    re.IGNORECASE,
)
# Where the project's own words are not: generated or binary files.
BINARY_SUFFIXES = {".png", ".npz", ".pdf", ".jpg", ".gz"}
UNTRACKED_DIRS = {".git", ".venv", ".hypothesis", ".mypy_cache", ".pytest_cache", ".ruff_cache",
                  "__pycache__", "build", "install", "log", "out"}  # fmt: skip


def tracked_files() -> list[Path]:
    """The repository's files as git sees them (tracked, and new ones not ignored); a tree walk
    where there is no git checkout (a source tarball built with colcon)."""
    try:
        listing = subprocess.run(
            ["git", "ls-files", "-z", "--cached", "--others", "--exclude-standard"],
            cwd=ROOT,
            capture_output=True,
            check=True,
        ).stdout.decode()
        return [ROOT / name for name in listing.split("\0") if name]
    except (OSError, subprocess.CalledProcessError):
        files: list[Path] = []
        for top, dirs, names in os.walk(ROOT):
            dirs[:] = [d for d in dirs if d not in UNTRACKED_DIRS]
            files += [Path(top) / name for name in names]
        return files


def citations_outside_the_repository(text: str) -> list[str]:
    return [" ".join(m.group(0).split()) for m in FORBIDDEN.finditer(text)]


def test_the_rule_catches_what_it_forbids_and_nothing_else() -> None:
    nickname = "se" + "ed"
    for bad in (
        "PAPER" + "_FACTS",
        f"the {nickname}'s design",
        f"per the {nickname}, 40 segments",
        f"over the\n    # {nickname}'s 40 segments",
        f"Geometry facts of the {nickname} design",
        f"minimum time in wrap ({nickname}: 6.5 s)",
    ):
        assert citations_outside_the_repository(bad), bad
    for fine in (
        "the RNG seed and the case that broke it",
        "seeded hostile cases",
        "--seed 1",
        "seed of the simulated sensor noise",
        f"the paper's actuator ({TITLE})",
    ):
        assert not citations_outside_the_repository(fine), fine


def test_no_tracked_file_cites_the_paper_by_a_name_from_outside_the_repository() -> None:
    files = tracked_files()
    assert ROOT / "README.md" in files and ROOT / "docs" / "REFERENCES.md" in files
    found = []
    for path in files:
        if path.suffix in BINARY_SUFFIXES or not path.is_file():
            continue
        try:
            text = path.read_text(encoding="utf-8")
        except UnicodeDecodeError:
            continue
        found += [f"{path.relative_to(ROOT)}: {c}" for c in citations_outside_the_repository(text)]
    assert not found, (
        "cite the paper by its title or as 'the paper' plus section or figure "
        "(docs/REFERENCES.md); for a random seed say 'the RNG seed':\n" + "\n".join(found)
    )


def test_the_references_name_the_paper_once() -> None:
    text = (ROOT / "docs" / "REFERENCES.md").read_text(encoding="utf-8")
    assert text.count(TITLE) == 1 and "Supplementary Data" in text
