"""Physics of the tapered soft pneumatic arm (pure numpy/scipy, no ROS).

Read it top-down; each layer imports only the ones above it (test_model_layout checks it):

1. The arm and its silicone: ``geometry`` (radii, chamber, sucker layout), ``material`` (Gent),
   ``errors``, ``calibration`` (the one global gain).
2. The section law, one per level: ``beam`` (level 1, small-strain), ``section_fe`` with
   ``section_assembly`` and ``mesh`` (level 2, finite-strain section FE, offline),
   ``table_data`` and ``tables`` (level 3, level 2 tabulated); ``limits`` (the one pressure
   check every level shares) and ``shape`` (from a section law to the bent arm).
3. The rod: ``rod`` (level 4, the planar rod carrying the level-2 law).
4. The scenes: ``suckers`` (the soft cups), ``force`` (the force rig: the arm pressing on a
   flat surface), ``wrap`` (the curved object), ``wrap_estimates`` (its level-3 candidates).
5. The level rule: ``levels`` (each need's candidates, their measured error and cost, and
   the rule: the cheapest one within the tolerance answers). The command line (``cli``) and
   the charts (``charts``) sit on top.
"""

from octogripper_ros.model.errors import ConvergenceError, ModelError
from octogripper_ros.model.geometry import Design, chamber_volume_mm3

__all__ = ["ConvergenceError", "Design", "ModelError", "chamber_volume_mm3"]
