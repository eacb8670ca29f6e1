"""The gripper's URDF: it expands and parses as ROS tools read it, its dimensions are the
model's, and the joints joint_states carries are the URDF's and stay within its limits."""

from __future__ import annotations

import math
import re
import subprocess
import sys

import numpy as np
import pytest
import yaml
from urdf_helpers import ROOT, expand, moving_joints, robot

from octogripper_ros import description as d
from octogripper_ros.model.geometry import Design
from octogripper_ros.model.tables import max_pressure_kpa

GRIPPERS = {"alpha_4_5": 4.5, "alpha_9": 9.0}


@pytest.mark.parametrize("gripper", sorted(GRIPPERS))
def test_the_xacro_expands_and_parses_with_the_model_dimensions(gripper: str) -> None:
    model = robot(gripper=gripper)
    assert model.get_root() == d.BASE_LINK
    design = Design(alpha_deg=GRIPPERS[gripper])
    links = {link.name: link for link in model.links}
    step = design.length_mm / d.SEGMENTS
    total_mass = 0.0
    for k in range(d.SEGMENTS):
        link = links[f"octogripper_segment_{k + 1}"]
        cylinder = link.visual.geometry
        z_mid = design.length_mm - (k + 0.5) * step
        assert cylinder.radius == pytest.approx(float(design.r_o(z_mid)) * 1e-3, rel=1e-4)
        assert cylinder.length == pytest.approx(step * 1e-3)
        assert link.collision.geometry.radius == cylinder.radius
        total_mass += link.inertial.mass
    solid = (1 - design.chamber_fraction) * math.pi * design.length_mm / 3 * 1e-9
    r1, r2 = design.tip_radius_mm, design.base_radius_mm
    assert total_mass == pytest.approx(d.DENSITY_KG_M3 * solid * (r1 * r1 + r1 * r2 + r2 * r2))


def test_the_alpha_9_arm_weighs_what_the_paper_says_the_gripper_weighs() -> None:
    # "Octopus Arm-Inspired Tapered Soft Actuators with Suckers for Improved Grasping": the
    # alpha = 9 deg gripper's 27 N lift is over 24 times its weight (under ~115 g).
    mass = sum(link.inertial.mass for link in robot(gripper="alpha_9").links if link.inertial)
    assert 0.9 * 27.0 / 24 / 9.81 < mass < 1.1 * 27.0 / 24 / 9.81


def test_prefix_and_parent_put_the_gripper_on_a_flange() -> None:
    model = robot(prefix="left/", parent="tool0", xyz="0 0 0.05", rpy="0 1.5708 0")
    assert model.get_root() == "tool0"
    mount = next(j for j in model.joints if j.name == "left/octogripper_mount")
    assert (mount.parent, mount.child, mount.type) == ("tool0", "left/octogripper", "fixed")
    assert mount.origin.xyz == [0.0, 0.0, 0.05]
    assert set(moving_joints(model)) == set(d.joint_names("left/"))
    assert all(link.name == "tool0" or link.name.startswith("left/") for link in model.links)


def test_two_grippers_fit_in_one_description() -> None:
    macro = (ROOT / "urdf" / "octogripper.macro.xacro").as_posix()
    text = f"""<robot name="two" xmlns:xacro="http://www.ros.org/wiki/xacro">
      <xacro:include filename="{macro}"/><link name="flange"/>
      <xacro:octogripper prefix="left/" parent="flange" gripper="alpha_4_5" xyz="0 0.05 0"/>
      <xacro:octogripper prefix="right/" parent="flange" gripper="alpha_9" xyz="0 -0.05 0"/>
    </robot>"""
    path = ROOT / "test" / "_two_grippers.urdf.xacro"
    try:
        path.write_text(text)
        from urdf_parser_py.urdf import URDF

        model = URDF.from_xml_string(expand(path).encode())
    finally:
        path.unlink()
    assert set(moving_joints(model)) == set(d.joint_names("left/") + d.joint_names("right/"))
    # urdfdom (robot_state_publisher, RViz, MoveIt) refuses top-level materials sharing a name.
    materials = [m.name for m in model.materials]
    assert len(materials) == len(set(materials)) == 2, materials


def test_an_unknown_gripper_is_refused_by_name() -> None:
    xacro_cli = "import sys, xacro; sys.argv[0] = 'xacro'; xacro.main()"
    run = subprocess.run(
        [sys.executable, "-c", xacro_cli, str(ROOT / "urdf" / "octogripper.urdf.xacro"),
         "gripper:=alpha_7"],
        capture_output=True, text=True, timeout=60,
    )  # fmt: skip
    assert run.returncode != 0
    assert "gripper 'alpha_7' is not one of alpha_4_5, alpha_9" in run.stderr


def test_the_gripper_joint_is_the_action_position_and_the_bend_joints_have_model_limits() -> None:
    for gripper, taper in GRIPPERS.items():
        joints = moving_joints(robot(gripper=gripper))
        assert list(joints) == d.joint_names()
        assert joints[d.GRIPPER_JOINT] == (0.0, 1.0)
        design = Design(alpha_deg=taper)
        at_top = d.bend_angles(design, max_pressure_kpa(design))
        for k, angle in enumerate(at_top):
            lower, upper = joints[d.bend_joint(k + 1)]
            assert lower == 0.0 and angle <= upper < angle + 0.002


def test_the_shipped_dimensions_are_what_the_model_gives_now() -> None:
    run = subprocess.run(
        [sys.executable, str(ROOT / "scripts" / "build_urdf_dimensions.py"), "--check"],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    fix = "run `python scripts/build_urdf_dimensions.py`, commit urdf/octogripper_dimensions.yaml"
    assert run.returncode == 0, f"{run.stdout}{run.stderr}\n{fix}"


@pytest.mark.parametrize("taper", sorted(GRIPPERS.values()))
def test_bend_positions_stay_within_the_urdf_limits_over_every_pressure(taper: float) -> None:
    gripper = next(name for name, t in GRIPPERS.items() if t == taper)
    limits = moving_joints(robot(gripper=gripper))
    table = d.BendTable(Design(alpha_deg=taper))
    for kpa in [-50.0, -1e-9, float("nan"), *np.linspace(0.0, 320.0, 97), 1e6, float("inf")]:
        angles = table.at(kpa)
        for k, angle in enumerate(angles):
            lower, upper = limits[d.bend_joint(k + 1)]
            assert lower <= angle <= upper, (kpa, k, angle, upper)
    curled, straight = table.at(250.0), table.at(0.0)
    assert straight == pytest.approx([0.0] * d.SEGMENTS, abs=1e-12)
    assert all(a > 0.1 for a in curled)
    assert curled == sorted(curled)  # the tip curls tighter than the base


def test_the_table_follows_the_model_between_its_grid_points() -> None:
    design = Design(alpha_deg=4.5)
    table = d.BendTable(design)
    for kpa in (12.5, 101.0, 247.5):
        assert table.at(kpa) == pytest.approx(list(d.bend_angles(design, kpa)), abs=0.01)


def test_the_gripper_position_is_the_wrap_fraction() -> None:
    assert d.wrap_fraction(125.0, 250.0) == 0.5
    assert d.wrap_fraction(None, 250.0) == 0.0
    assert d.wrap_fraction(-3.0, 250.0) == 0.0
    assert d.wrap_fraction(260.0, 250.0) == 1.0


def test_joint_prefixes_follow_the_frame_id() -> None:
    assert d.prefix_of("octogripper") == ""
    assert d.prefix_of("left/octogripper") == "left/"
    assert d.prefix_of("tool_flange") == "tool_flange_"


def test_the_readme_moveit_config_names_the_urdf_joints() -> None:
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    blocks = re.findall(r"```yaml\n(.*?)```", readme, re.S)
    config = next(yaml.safe_load(b) for b in blocks if "moveit_simple_controller_manager" in b)
    manager = config["moveit_simple_controller_manager"]
    urdf_joints = set(moving_joints(robot()))
    for name in manager["controller_names"]:
        assert set(manager[name]["joints"]) <= urdf_joints
        assert manager[name]["joints"] == [d.GRIPPER_JOINT]
    srdf = next(b for b in re.findall(r"```xml\n(.*?)```", readme, re.S) if "<group" in b)
    named = set(re.findall(r'joint name="([^"]+)"', srdf))
    assert named <= urdf_joints and d.GRIPPER_JOINT in named


def test_the_readme_effort_figure_is_the_models() -> None:
    from octogripper_ros.task.effort import EffortModel

    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    found = re.search(r"e\.g\. ([\d.]+) N at 250 kPa for α = 4\.5°", readme)
    assert found is not None
    model = EffortModel(Design(alpha_deg=4.5)).force_n(250.0)
    assert abs(float(found.group(1)) - model) <= 0.05, model
