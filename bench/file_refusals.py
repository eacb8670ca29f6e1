"""Hostile files at every entry point: the time and peak memory of each refusal.

For each entry point that reads a file (test/hostile_files.py: the nodes' profile, scene and
parameter files, the demo, the standalone boards) and each hostile kind (an alias bomb, 20 000
nested brackets, a 200 000-item list, binary, a FIFO, /dev/zero, ...), runs the command once
under the same limits as test_hostile_files (30 CPU-s, 1 GiB of address space) and prints its
exit status, lines on stderr, wall and CPU seconds and peak RSS (CPU time is what a refusal
costs whatever else the machine runs; wall time follows the load). The test asserts the
behaviour (exit 2, one short line); this prints the figures.

    .venv/bin/python bench/file_refusals.py [--jobs N]
"""

from __future__ import annotations

import argparse
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "test"))

from hostile_files import ENTRY_POINTS, KINDS, EntryPoint, Kind, Outcome, run_on


def one(entry: EntryPoint, kind: Kind) -> tuple[str, str, Outcome]:
    with tempfile.TemporaryDirectory(prefix="hostile_") as tmp:
        return entry.name, kind.name, run_on(entry, kind, Path(tmp))


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--jobs", type=int, default=2, help="commands run side by side")
    args = parser.parse_args()
    cases = [(e, k) for e in ENTRY_POINTS for k in KINDS]
    with ThreadPoolExecutor(args.jobs) as pool:
        results = list(pool.map(lambda case: one(*case), cases))
    print(f"{'entry point':24} {'kind':24} exit lines  wall_s   cpu_s  rss_MB")
    for entry, kind, o in results:
        lines = len(o.stderr.strip().splitlines())
        print(
            f"{entry:24} {kind:24} {o.returncode:4} {lines:5} {o.seconds:7.2f} {o.cpu_s:7.2f} "
            f"{o.max_rss_kb / 1024:7.1f}"
        )
    worst = max(results, key=lambda r: r[2].max_rss_kb)
    costliest = max(results, key=lambda r: r[2].cpu_s)
    refused = sum(
        o.returncode == 2 and len(o.stderr.strip().splitlines()) == 1 for *_, o in results
    )
    print(
        f"{refused} of {len(results)} refused with exit 2 and one line; "
        f"peak RSS {worst[2].max_rss_kb / 1024:.0f} MB ({worst[0]}, {worst[1]}); "
        f"most CPU {costliest[2].cpu_s:.2f} s ({costliest[0]}, {costliest[1]})"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
