"""The arm as a robot description sees it: the URDF's segments and the joints /joint_states
carries, from the actuator model (no ROS).

The URDF (urdf/octogripper.urdf.xacro) draws the tapered arm as a chain of SEGMENTS rigid
frusta (cylinders of their mean radius), each hinged on a revolute joint about z at its base: x
along the unbent arm, y toward the suckers, the frame of the arm_shape marker (model/shape.py).
Their lengths, radii, masses and inertias come from the model's geometry (Design.r_o, the
chamber fraction), and each bend joint's upper limit is the angle the model gives it at the
highest pressure it answers (model/tables.max_pressure_kpa), so a published position can never
leave its limits. `octogripper_joint` is the gripper action's position: the fraction of the wrap
reached, measured inflation / the profile's wrap pressure, 0 (open) .. 1 (curled).

urdf/octogripper_dimensions.yaml holds these numbers for the shipped grippers; scripts/
build_urdf_dimensions.py writes it and test_description.py fails when it is stale.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from octogripper_ros.model.geometry import Design
from octogripper_ros.model.tables import bend, max_pressure_kpa
from octogripper_ros.resources import package_dir

SEGMENTS = 10
# Mold Star 30 cured silicone: specific gravity 1.18 (Smooth-On's technical bulletin). The
# chamber's volume (the design's chamber_fraction of every section) is left out.
DENSITY_KG_M3 = 1180.0
GRIPPER_JOINT = "octogripper_joint"
BASE_LINK = "octogripper"
# Grid of the bend table: the angles are smooth in pressure, and a 5 kPa grid is built in ~0.4 s
# at configure (a model evaluation costs ~2-8 ms).
TABLE_STEP_KPA = 5.0


def bend_joint(index: int) -> str:
    """Name of the joint at the base of segment `index` (1 = the one at the arm's base)."""
    return f"octogripper_bend_{index}"


def joint_names(prefix: str = "") -> list[str]:
    """Every moving joint of the URDF, in the order /joint_states carries them."""
    return [prefix + GRIPPER_JOINT] + [prefix + bend_joint(i) for i in range(1, SEGMENTS + 1)]


def prefix_of(frame_id: str) -> str:
    """The URDF prefix whose base link is `frame_id` ('left/octogripper' -> 'left/'); a frame
    named otherwise is its own prefix followed by '_' ('tool_flange' -> 'tool_flange_')."""
    if frame_id.endswith(BASE_LINK):
        return frame_id[: -len(BASE_LINK)]
    return f"{frame_id}_"


def wrap_fraction(inflation_kpa: float | None, wrap_kpa: float) -> float:
    """The gripper's position: measured inflation / wrap pressure, clipped to 0..1."""
    return min(max((inflation_kpa or 0.0) / wrap_kpa, 0.0), 1.0)


@dataclass(frozen=True)
class Segment:
    """One rigid piece of the URDF's arm (SI units, its own frame at its base)."""

    length_m: float
    radius_base_m: float
    radius_tip_m: float
    mass_kg: float
    com_x_m: float  # centre of mass along the segment's axis, from its base
    ixx: float  # about the axis (kg m^2), at the centre of mass
    iyy: float  # about a transverse axis (= izz)
    bend_limit_rad: float

    @property
    def mean_radius_m(self) -> float:
        return 0.5 * (self.radius_base_m + self.radius_tip_m)


def _frustum(design: Design, z_base_mm: float, z_tip_mm: float) -> tuple[float, ...]:
    """Mass, centre of mass and inertias of the silicone between two stations (z from the tip),
    by slicing it into thin discs."""
    n = 200
    s = (np.arange(n) + 0.5) / n  # along the segment, 0 at its base
    z = z_base_mm + (z_tip_mm - z_base_mm) * s
    r = design.r_o(z) * 1e-3
    length = abs(z_base_mm - z_tip_mm) * 1e-3
    dm = DENSITY_KG_M3 * (1.0 - design.chamber_fraction) * math.pi * r**2 * (length / n)
    mass = float(dm.sum())
    x = s * length
    com = float((dm * x).sum() / mass)
    ixx = float((0.5 * dm * r**2).sum())
    iyy = float((dm * (0.25 * r**2 + (x - com) ** 2)).sum())
    return mass, com, ixx, iyy


def bend_angles(design: Design, inflation_kpa: float) -> npt.NDArray[np.float64]:
    """Each bend joint's angle (rad) at a measured inflation: the turn between the chords of
    consecutive segments of the model's bent inner line (model level 3, pressure clamped into
    the model's range), never below 0."""
    shape = bend(design, inflation_kpa, clamp=True)
    xy = shape.inner_line_xy_mm
    stations = np.linspace(0, len(xy) - 1, SEGMENTS + 1).round().astype(int)
    chords = np.diff(xy[stations], axis=0)
    heading = np.unwrap(np.arctan2(chords[:, 1], chords[:, 0]))
    unbent = -math.radians(design.alpha_deg) / 2.0 if design.tapered else 0.0
    turns = np.diff(np.concatenate([[unbent], heading]))
    return np.maximum(turns, 0.0)


def arm_segments(design: Design) -> list[Segment]:
    """The URDF's segments, base to tip, with their bend limits."""
    limits = bend_angles(design, max_pressure_kpa(design))
    step = design.length_mm / SEGMENTS
    segments = []
    for k in range(SEGMENTS):
        z_base, z_tip = design.length_mm - k * step, design.length_mm - (k + 1) * step
        mass, com, ixx, iyy = _frustum(design, z_base, z_tip)
        segments.append(
            Segment(
                length_m=step * 1e-3,
                radius_base_m=float(design.r_o(z_base)) * 1e-3,
                radius_tip_m=float(design.r_o(z_tip)) * 1e-3,
                mass_kg=mass,
                com_x_m=com,
                ixx=ixx,
                iyy=iyy,
                # rounded up to the milliradian the file keeps, so the limit holds the angle
                bend_limit_rad=math.ceil(float(limits[k]) * 1000.0 + 1e-9) / 1000.0,
            )
        )
    return segments


class BendTable:
    """bend_angles on a TABLE_STEP_KPA grid, interpolated: a joint_states message per sample
    costs microseconds instead of a model evaluation. Angles stay within the URDF's limits
    (interpolation never leaves the range of its grid values)."""

    def __init__(self, design: Design) -> None:
        self.design = design
        top = max_pressure_kpa(design)
        self.pressures_kpa = np.append(np.arange(0.0, top - 1e-9, TABLE_STEP_KPA), top)
        self.angles = np.array([bend_angles(design, p) for p in self.pressures_kpa])

    def at(self, inflation_kpa: float) -> list[float]:
        """Bend joint angles (rad), base to tip, at a measured inflation (any finite value)."""
        grid = self.pressures_kpa
        p = min(max(inflation_kpa, grid[0]), grid[-1]) if math.isfinite(inflation_kpa) else 0.0
        # One bracket for every joint (this runs on the serial I/O thread: ~10 us, not ~200).
        k = min(int(np.searchsorted(grid, p, side="right")) - 1, len(grid) - 2)
        w = (p - grid[k]) / (grid[k + 1] - grid[k])
        angles: list[float] = ((1.0 - w) * self.angles[k] + w * self.angles[k + 1]).tolist()
        return angles


def urdf_xml(gripper: str = "alpha_4_5", prefix: str = "") -> str:
    """The gripper's URDF (urdf/octogripper.urdf.xacro expanded), e.g. for robot_description."""
    import xacro

    doc = xacro.process_file(
        str(package_dir("urdf", "octogripper.urdf.xacro")),
        mappings={"gripper": gripper, "prefix": prefix},
    )
    return str(doc.toxml())


def dimensions_yaml(tapers_deg: dict[str, float]) -> str:
    """urdf/octogripper_dimensions.yaml: per gripper name, the segments the xacro draws."""
    lines = [
        "# The URDF's arm segments (SI units), from the actuator model: do not edit by hand.",
        "# Written by scripts/build_urdf_dimensions.py (octogripper_ros/description.py says how);",
        "# test/test_description.py fails when the model no longer gives these numbers.",
    ]
    for name, taper in tapers_deg.items():
        design = Design(alpha_deg=taper)
        lines += [f"{name}:", f"  taper_deg: {taper}", "  segments:"]
        for s in arm_segments(design):
            lines.append(
                f"    - {{length: {s.length_m:.6g}, radius: {s.mean_radius_m:.6g}, "
                f"mass: {s.mass_kg:.6g}, com_x: {s.com_x_m:.6g}, ixx: {s.ixx:.6g}, "
                f"iyy: {s.iyy:.6g}, bend_limit: {s.bend_limit_rad:.3f}}}"
            )
    return "\n".join(lines) + "\n"
