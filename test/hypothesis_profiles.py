"""Hypothesis settings by run: under `make mutants` a failing example kills the mutant as it
is, without the minutes hypothesis would spend shrinking it for a human to read."""

from __future__ import annotations

import os

from hypothesis import Phase, settings

settings.register_profile(
    "mutants", phases=[Phase.explicit, Phase.reuse, Phase.generate], print_blob=False
)
MUTANTS = bool(os.environ.get("OCTOGRIPPER_MUTANTS"))
if MUTANTS:
    settings.load_profile("mutants")


def examples(n: int) -> int:
    """`n` examples; under make mutants a quarter (each of ~1000 mutants reruns the test)."""
    return max(25, n // 4) if MUTANTS else n
