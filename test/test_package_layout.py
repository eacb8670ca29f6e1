"""colcon builds the package into the layout `ros2 run` and `ros2 launch` rely on."""

from __future__ import annotations

import ast
import os
import py_compile
import re
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
from launch_files import LAUNCH_FILES, LAUNCH_SOURCES, share_files, started

ROOT = Path(__file__).resolve().parents[1]
PKG = "octogripper_ros"
EXECUTABLES = ("driver_node", "sim_board_node", "task_node", "recorder_node", "phase_marker_node")


def colcon(work: Path, *args: str, env: dict[str, str] | None = None):
    exe = Path(sys.executable).with_name("colcon")
    if not exe.exists():
        exe = Path(shutil.which("colcon") or "colcon")
    return subprocess.run(
        [str(exe), "--log-base", str(work / "log"), *args],
        cwd=work,
        capture_output=True,
        text=True,
        timeout=300,
        env=env,
    )


def bases(work: Path) -> list[str]:
    return [
        "--base-paths",
        str(ROOT),
        "--build-base",
        str(work / "build"),
        "--install-base",
        str(work / "install"),
    ]


@pytest.fixture(scope="module")
def workspace(tmp_path_factory: pytest.TempPathFactory) -> Path:
    work = tmp_path_factory.mktemp("colcon")
    result = colcon(work, "build", *bases(work))
    assert result.returncode == 0, result.stdout + result.stderr
    return work


@pytest.fixture(scope="module")
def install(workspace: Path) -> Path:
    return workspace / "install" / PKG


def test_colcon_test_runs_pytest_and_test_result_counts_what_ran(workspace: Path) -> None:
    # One quick test, from a shell that would let DDS out: the run confines itself anyway.
    env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE="SUBNET")
    only = "test/test_reporting.py::test_keys_are_independent"
    result = colcon(workspace, "test", *bases(workspace), "--pytest-args", only, env=env)
    assert result.returncode == 0, result.stdout + result.stderr
    summary = colcon(workspace, "test-result", "--test-result-base", str(workspace / "build"))
    assert "Summary: 1 test, 0 errors, 0 failures, 0 skipped" in summary.stdout, summary.stdout
    log = (workspace / "log" / "latest_test" / PKG / "stdout_stderr.log").read_text()
    assert "-m pytest" in log or "passed" in log
    assert "confined to localhost" in log and "SUBNET ignored" in log


def test_executables_are_where_ros2_run_looks(install: Path) -> None:
    for exe in EXECUTABLES:
        path = install / "lib" / PKG / exe
        assert path.is_file() and os.access(path, os.X_OK), path


def test_ament_index_and_share_files(install: Path) -> None:
    share = install / "share"
    assert (share / "ament_index" / "resource_index" / "packages" / PKG).is_file()
    assert (share / PKG / "package.xml").is_file()
    for name in ("config/driver.yaml", "config/scenes/sheet.yaml", "launch/driver.launch.py"):
        assert (share / PKG / name).is_file(), name


def test_everything_a_launch_file_names_is_installed(install: Path) -> None:
    share = install / "share" / PKG
    for path in LAUNCH_FILES:
        assert (share / "launch" / path.name).is_file(), path.name
        for parts in share_files(ast.parse(path.read_text(encoding="utf-8"))):
            assert share.joinpath(*parts).is_file(), (path.name, parts)
    for path in LAUNCH_SOURCES:
        for item in started(path):
            if item.package == PKG:
                exe = install / "lib" / PKG / item.executable
                assert exe.is_file() and os.access(exe, os.X_OK), (path.name, exe)
    for name in ("urdf/octogripper.urdf.xacro", "urdf/octogripper.macro.xacro",
                 "urdf/octogripper_dimensions.yaml", "rviz/octogripper.rviz",
                 "foxglove/octogripper_layout.json"):  # fmt: skip
        assert (share / name).is_file(), name
    plot = install / "lib" / PKG / "octogripper-plot"
    assert plot.is_file() and os.access(plot, os.X_OK)


def test_installed_executable_runs_and_rejects_a_bad_parameter(install: Path) -> None:
    site = next((install / "lib").glob("python3.*/site-packages"))
    env = dict(
        os.environ,
        PYTHONPATH=f"{site}{os.pathsep}{os.environ.get('PYTHONPATH', '')}",
        AMENT_PREFIX_PATH=str(install),
    )
    result = subprocess.run(
        [str(install / "lib" / PKG / "driver_node"), "--ros-args", "-p", "retries:=99"],
        env=env,
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert result.returncode == 2
    assert "retries" in result.stderr


def test_package_xml_is_format_3_ament_python() -> None:
    root = ET.parse(ROOT / "package.xml").getroot()
    assert root.get("format") == "3"
    assert root.findtext("name") == PKG
    assert root.findtext("export/build_type") == "ament_python"


# rosdep keys of the Python libraries the code imports (the ROS packages keep their names).
PYTHON_KEYS = {
    "serial": "python3-serial",
    "numpy": "python3-numpy",
    "scipy": "python3-scipy",
    "yaml": "python3-yaml",
    "matplotlib": "python3-matplotlib",
    "pytest": "python3-pytest",
    "hypothesis": "python3-hypothesis",
    "mcap": "mcap-ros2-support",
    "mcap_ros2": "mcap-ros2-support",
    "urdf_parser_py": "urdfdom_py",
    "rosbags": "python3-rosbags-pip",
}


def type_checking_only(tree: ast.AST) -> set[ast.AST]:
    """The nodes under `if TYPE_CHECKING:`: imported by a type checker, never at run time."""
    return {
        inner
        for node in ast.walk(tree)
        if isinstance(node, ast.If) and ast.unparse(node.test).endswith("TYPE_CHECKING")
        for stmt in node.body
        for inner in ast.walk(stmt)
    }


def imported(*folders: str) -> set[str]:
    """rosdep keys of every module imported under these folders at run time (not stdlib, not
    our own)."""
    ours = {PKG} | {p.stem for p in (ROOT / "test").glob("*.py")}
    names: set[str] = set()
    for folder in folders:
        for path in (ROOT / folder).rglob("*.py"):
            tree = ast.parse(path.read_text())
            typing_only = type_checking_only(tree)
            for node in ast.walk(tree):
                if node in typing_only:
                    continue
                if isinstance(node, ast.Import):
                    names |= {a.name.split(".")[0] for a in node.names}
                elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                    names.add(node.module.split(".")[0])
    names -= set(sys.stdlib_module_names) | ours
    return {PYTHON_KEYS.get(n, n) for n in names}


def test_package_xml_declares_exactly_what_the_code_imports() -> None:
    root = ET.parse(ROOT / "package.xml").getroot()
    run = {e.text for e in root.iter("exec_depend")}
    test = {e.text for e in root.iter("test_depend")}
    launched = {i.package for path in LAUNCH_SOURCES for i in started(path)} - {PKG}
    assert run == imported(PKG, "launch") | launched, (
        "exec_depend must match the run-time imports and the packages launch files start"
    )
    # Tools the tests run rather than import: colcon (test_package_layout's builds), the AVR
    # compiler and its C library (conftest builds the firmware with them).
    tools = {"python3-colcon-common-extensions", "gcc-avr", "avr-libc"}
    assert test | run >= imported("test") and tools <= test
    assert test - tools <= imported("test") - run


def test_launch_files_compile() -> None:
    for path in (ROOT / "launch").glob("*.launch.py"):
        py_compile.compile(str(path), doraise=True)


def test_the_readme_layout_says_what_every_top_level_module_is() -> None:
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    layout = readme[readme.index("## Layout") :]
    listed = set(re.findall(rf"^{PKG}/(\S+)\s+\S", layout, re.MULTILINE))
    package = ROOT / PKG
    present = {p.name for p in package.glob("*.py") if p.name != "__init__.py"} | {
        f"{p.name}/" for p in package.iterdir() if (p / "__init__.py").is_file()
    }
    assert listed == present, (
        f"README's Layout lacks {sorted(present - listed)}, lists gone {sorted(listed - present)}"
    )
