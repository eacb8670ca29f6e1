"""Physics of the tapered soft pneumatic arm (pure numpy/scipy, no ROS).

Fidelity levels:
  1. ``beam``       small-strain beam (pressure moment over E*I), the cheap and wrong baseline;
  2. ``section_fe`` finite-strain Gent cross-section FE, kappa(z) = g(P/mu)/R_o(z) (offline);
  3. ``tables``     precomputed level-2 tables with interpolation (real time: ``tables.bend``);
  4. ``rod``        planar rod with the level-2 law and contact along the body (wall force).
"""

from octogripper_ros.model.errors import ConvergenceError, ModelError
from octogripper_ros.model.geometry import Design, chamber_volume_mm3

__all__ = ["ConvergenceError", "Design", "ModelError", "chamber_volume_mm3"]
