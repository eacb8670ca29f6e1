"""The model's one global calibration constant.

CURVATURE_GAIN multiplies the level-2 section curvature (and so levels 3 and 4, which are built
on it). It is fitted only to the two published average curvatures at 200 kPa, K = 2
(alpha = 3 deg: 0.0282 /mm, alpha = 13.5 deg: 0.0134 /mm), as the geometric mean of
published / predicted (least squares in log kappa), with level 2 on the table mesh
(h = TABLE_H). Everything else the model says is prediction. Uncalibrated, level 2 is 13-23 %
above the paper's FE, plausibly the clamped base and tip cap the section model leaves out.
scripts/build_model_tables.py refits it and fails if this literal is stale.
"""

from __future__ import annotations

import math

PUBLISHED_200KPA_K2 = {3.0: 0.0282, 13.5: 0.0134}  # alpha_deg -> average curvature (1/mm)
TABLE_H = 0.05  # level-2 mesh size (in R_o) the tables and the fit use
CURVATURE_GAIN = 0.8488  # fitted by scripts/build_model_tables.py (h = 0.05)


def fit_gain(predicted: dict[float, float]) -> float:
    """Geometric-mean gain that best maps predicted to published curvatures (log LSQ)."""
    logs = [math.log(PUBLISHED_200KPA_K2[a] / predicted[a]) for a in PUBLISHED_200KPA_K2]
    return math.exp(sum(logs) / len(logs))
