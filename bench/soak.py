"""Soak: many randomized sheet tasks on the simulated board through the real ROS graph.

    python bench/soak.py [--runs 100] [--seed 1] [--faults]

Each run draws a scene (object or none, weight, seal time, a knock in transit), sensor noise and
an inflation leak, and with --faults also a link cut at a random moment. It runs start_task with
shortened arm timings and checks that the attempt ends (no phase stuck), that it ends the way
the scene says it must (delivered, attach timeout, object lost, link lost), and that the board
never saw more than the envelope allows. Prints the figures; exits 0 when nothing got stuck.
"""

from __future__ import annotations

import argparse
import math
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import numpy as np
from _graph import graph, profile_with, sim_boards, write_yaml
from std_srvs.srv import Trigger

from octogripper_ros.safety import HARD_CAP_INFLATION_KPA
from octogripper_ros.sim.scene import flat_pull_off_n

TIMINGS = {
    "seal_settle_s": 0.2,
    "lift_s": 0.3,
    "wrap_s": 0.4,
    "transport_s": 1.2,
    "attach_timeout_s": 3.0,
    "release_s": 0.5,
}
RUN_DEADLINE_S = 25.0


@dataclass
class Draw:
    present: bool
    weight_n: float
    contact_delay_s: float
    knock_after_seal_s: float | None
    noise_kpa: float
    leak_per_s: float
    cut_after_s: float | None

    def expected(self) -> set[str]:
        """Outcomes a correct controller may end with for this draw."""
        if not self.present:
            return {"attach_timeout"} | ({"link_lost"} if self.cut_after_s is not None else set())
        ok = {"delivered"}
        if self.weight_n > flat_pull_off_n(4.5):  # too heavy: drops as soon as it is lifted
            ok = {"object_lost", "attach_timeout"}
        if self.knock_after_seal_s is not None:
            ok |= {"object_lost"}
        if self.cut_after_s is not None:
            # A cut while releasing shows first as the driver refusing the vent: driver_fault.
            ok |= {"link_lost", "driver_fault"}
        return ok


def draw(rng: np.random.Generator, faults: bool) -> Draw:
    present = rng.random() < 0.85
    return Draw(
        present=present,
        weight_n=float(rng.choice([rng.uniform(0.01, 1.0), rng.uniform(1.5, 3.0)], p=[0.9, 0.1])),
        contact_delay_s=float(rng.uniform(0.3, 1.5)),
        knock_after_seal_s=float(rng.uniform(0.6, 2.5)) if rng.random() < 0.3 else None,
        noise_kpa=float(rng.uniform(0.1, 0.8)),
        leak_per_s=float(rng.choice([0.0, rng.uniform(0.0, 0.3)])),
        cut_after_s=float(rng.uniform(0.5, 4.0)) if faults and rng.random() < 0.2 else None,
    )


def scene_of(d: Draw) -> dict:
    if not d.present:
        return {"name": "soak", "object": None}
    obj = {
        "surface": "smooth",
        "weight_n": d.weight_n,
        "contact_delay_s": d.contact_delay_s,
        "seal_duration_s": 0.02,
    }
    if d.knock_after_seal_s is not None:
        obj["disturbance"] = {"after_seal_s": d.knock_after_seal_s, "load_n": 3.0}
    return {"name": "soak", "object": obj}


@dataclass
class Result:
    outcome: str
    stuck: bool
    max_kpa: float
    slip_induced: bool
    slip_detected: bool
    phases: list[str]


def run_once(d: Draw, tmp: Path, i: int, profile: str) -> Result:
    scene = write_yaml(tmp / f"scene_{i}.yaml", scene_of(d))
    with graph(scene, profile, d.noise_kpa, seed=i) as g:
        sim_boards(g.driver)[0].board.world.set_leak(d.leak_per_s)
        g.start_client.wait_for_service(timeout_sec=5.0)
        deadline = time.monotonic() + 5.0
        while time.monotonic() < deadline:  # the task refuses until it sees the driver
            answer = g.start_client.call(Trigger.Request(), timeout_sec=2.0)
            if answer is not None and answer.success:
                break
            time.sleep(0.05)
        t0 = time.monotonic()
        cut = False
        while time.monotonic() - t0 < RUN_DEADLINE_S:
            if d.cut_after_s is not None and not cut and time.monotonic() - t0 > d.cut_after_s:
                sim_boards(g.driver)[0].cut_link()
                cut = True
            if "attach" in g.phases and g.phase() in ("idle", "fault"):
                break
            time.sleep(0.01)
        finished = g.task.core.machine.last_finished
        stuck = not ("attach" in g.phases and g.phase() in ("idle", "fault"))
        contact = g.board.world.contact
        # A slip counts as induced when the scene let go while the task still held the object.
        slip_induced = contact.detached_at is not None
        outcome = (
            "stuck"
            if stuck or finished is None
            else ("delivered" if finished.outcome == "delivered" else finished.reason.value)
        )
        return Result(
            outcome,
            stuck,
            g.board.max_inflation_seen_kpa,
            slip_induced,
            slip_induced and outcome == "object_lost",
            list(g.phases),
        )


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--runs", type=int, default=100)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--faults", action="store_true", help="also cut the link at random")
    args = parser.parse_args()
    rng = np.random.default_rng(args.seed)
    results: list[tuple[Draw, Result]] = []
    start = time.monotonic()
    with tempfile.TemporaryDirectory() as tmpdir:
        tmp = Path(tmpdir)
        profile = profile_with(tmp, "soak", **TIMINGS)
        for i in range(args.runs):
            d = draw(rng, args.faults)
            r = run_once(d, tmp, i, profile)
            results.append((d, r))
            mark = "ok" if r.outcome in d.expected() else f"UNEXPECTED {r.phases} {d}"
            print(
                f"run {i:4d}: {r.outcome:15s} expected {sorted(d.expected())}  "
                f"max {r.max_kpa:5.1f} kPa  {mark}",
                flush=True,
            )
    n = len(results)
    correct = sum(r.outcome in d.expected() for d, r in results)
    delivered = sum(r.outcome == "delivered" for _, r in results)
    stuck = sum(r.stuck for _, r in results)
    induced = sum(r.slip_induced and r.outcome != "attach_timeout" for _, r in results)
    detected = sum(r.slip_detected for _, r in results)
    peak = max((r.max_kpa for _, r in results), default=math.nan)
    print(
        f"\nsoak: {n} runs in {time.monotonic() - start:.0f} s (seed {args.seed}, "
        f"faults {'on' if args.faults else 'off'})"
    )
    print(f"  ended as the scene requires : {correct}/{n} ({100 * correct / max(n, 1):.1f} %)")
    print(f"  delivered                   : {delivered}/{n}")
    print(f"  induced slips detected      : {detected}/{induced}")
    print(f"  stuck phases                : {stuck}")
    print(
        f"  max inflation seen          : {peak:.1f} kPa (envelope 250, hard cap "
        f"{HARD_CAP_INFLATION_KPA:.0f})"
    )
    return 0 if stuck == 0 else 1


if __name__ == "__main__":
    raise SystemExit(main())
