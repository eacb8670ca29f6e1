#!/usr/bin/env python3
"""Write urdf/octogripper_dimensions.yaml (the URDF's segments) from the actuator model, for
every gripper profile in config/profiles (its task.arm_taper_deg). Run it after a change to
the model's geometry or tables; test/test_description.py fails until it is run.

    python scripts/build_urdf_dimensions.py [--check]
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from octogripper_ros.description import dimensions_yaml  # noqa: E402
from octogripper_ros.task.profiles import load_profile  # noqa: E402

OUT = ROOT / "urdf" / "octogripper_dimensions.yaml"


def shipped_tapers() -> dict[str, float]:
    profiles = sorted((ROOT / "config" / "profiles").glob("*.yaml"))
    return {p.stem: load_profile(p)[0].arm_taper_deg for p in profiles}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="exit 1 if the file is stale")
    args = parser.parse_args()
    text = dimensions_yaml(shipped_tapers())
    if args.check:
        stale = not OUT.is_file() or OUT.read_text(encoding="utf-8") != text
        print(f"{OUT.relative_to(ROOT)}: {'stale' if stale else 'up to date'}")
        return int(stale)
    OUT.write_text(text, encoding="utf-8")
    print(f"wrote {OUT.relative_to(ROOT)}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
