# The curved-surface attachment test of "Octopus Arm-Inspired Tapered Soft Actuators with
# Suckers for Improved Grasping" (the paper: docs/REFERENCES.md): a convex surface of curvature
# 1/260 mm^-1. The scene needs the sucker contact count: how many of the 14 connected suckers
# touch (and seal) follows the model's level-4 rod with its soft suckers on the object at the
# current inflation pressure. A straight arm meets it with its base sucker only, the count
# peaks near the model's best pressure (alpha 9 deg: ~169 kPa, published 170; alpha 4.5 deg:
# ~180 kPa, published 130), and an arm curled tighter than the object pushes it off again.
# It also reports the wrap pressure the task would command for this object.
# A light object (50 g): held once sealed, it peels off at a full 250 kPa curl.
name: curved
description: light convex object, radius 260 mm, contact from the level-4 rod with suckers
needs: [gas_volume, sucker_contact_count, wrap_pressure]
object:
  curvature_per_mm: 0.0038461538  # 1 / 260 mm
  surface: smooth
  weight_n: 0.5
  contact_delay_s: 2.0
  seal_duration_s: 0.02
