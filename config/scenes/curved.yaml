# The curved-surface attachment test of "Octopus Arm-Inspired Tapered Soft Actuators with
# Suckers for Improved Grasping" (the paper: docs/REFERENCES.md): a convex surface of curvature
# 1/260 mm^-1. The scene needs the sucker contact count: how many of the 14 connected suckers
# lie on it (and seal) follows the model's level-4 rod with its soft suckers and its weight,
# run through the paper's protocol (base sucker engaged, inflated, vacuum after) at the
# current inflation pressure. A straight arm lays its few base suckers on it, every sucker is
# on it from the model's best pressure (alpha 9 deg: 167.5 kPa, published 170; alpha 4.5 deg:
# 127.5 kPa, published 130), and an arm curled tighter hugs it.
# It also reports the wrap pressure the task would command for this object.
# An 80 g object: more than a straight arm's base suckers hold, held once the arm is curled.
name: curved
description: light convex object, radius 260 mm, contact from the level-4 rod with suckers
needs: [gas_volume, sucker_contact_count, wrap_pressure]
object:
  curvature_per_mm: 0.0038461538  # 1 / 260 mm
  surface: smooth
  weight_n: 0.8
  contact_delay_s: 2.0
  seal_duration_s: 0.02
