"""The shipped URDF as ROS tools would read it: expanded by xacro, parsed by urdf_parser_py."""

from __future__ import annotations

from pathlib import Path

import xacro
from urdf_parser_py.urdf import URDF

ROOT = Path(__file__).resolve().parents[1]
XACRO = ROOT / "urdf" / "octogripper.urdf.xacro"


def expand(path: Path = XACRO, **args: str) -> str:
    """The URDF text `xacro path name:=value ...` prints."""
    doc = xacro.process_file(str(path), mappings=args)
    return str(doc.toprettyxml(indent="  "))


def robot(**args: str) -> URDF:
    return URDF.from_xml_string(expand(XACRO, **args).encode())


def moving_joints(model: URDF) -> dict[str, tuple[float, float]]:
    """name -> (lower, upper) of every joint that is not fixed."""
    return {j.name: (j.limit.lower, j.limit.upper) for j in model.joints if j.type != "fixed"}
