# The seed's curved-surface test (PAPER_FACTS, Attachment): a convex surface of curvature
# 1/260 mm^-1. With model: bend, how many of the 14 connected suckers touch (and seal) follows
# the arm's level-3 bend shape at the current inflation pressure: a straight arm meets it with
# its first few suckers only, the count peaks near the published best pressure (130 kPa for
# alpha = 4.5 deg), and an arm curled tighter than the object lifts off it again. A light
# object (50 g): held from 0 kPa to past the best pressure, it peels off at a full 250 kPa curl.
name: curved
description: light convex object, radius 260 mm, contact from the bend shape
model: bend
object:
  curvature_per_mm: 0.0038461538  # 1 / 260 mm
  surface: smooth
  weight_n: 0.5
  contact_delay_s: 2.0
  seal_duration_s: 0.02
