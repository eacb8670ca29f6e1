"""The contact detector on the emulated ATmega2560: cycles per sample, flash and RAM.

    python bench/contact_firmware.py [--case NAME ...]

Each case of the shared table (test/data/contact_cases.yaml) is compiled into a small AVR
program (firmware/bench/contact_bench.c) that plays its stream through firmware/src/core/
contact.c, with the probe pin high around every `contact_update`, and run to its end on
simavr (firmware/bench/contact_bench_emu.c): the figures are emulated cycles at 16 MHz, the
method of bench/firmware.py, so the machine's load does not enter them. The decisions the
MCU made (a pulse on the decision pin) are held against the host build's on the same stream:
the AVR's float32 arithmetic (avr-libc's expf and sqrtf) decides on the same samples.
Flash and RAM: the same program built with and without the detector (avr-size), and
sizeof(contact_t) as the ELF's symbol table gives it.
"""

from __future__ import annotations

import argparse
import statistics
import subprocess
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "test"))

from contact_ports import run_c
from contact_table import SAMPLE, Case, load_cases

from octogripper_ros.emulated.paths import firmware_dir
from octogripper_ros.task.contact import ContactConfig, ContactDetector

F_CPU = 16_000_000
CASES = (
    "slip_is_lost_and_the_open_level_relearned",
    "no_false_seal_on_noise[rate_hz=1000,end_s=100.0,seed=0]",
    "sealed_at_vacuum_on",
    "noisy_line_raises_the_thresholds",
)
MAX_OPS = 6000  # the stream sits in flash below 64 KB (9 bytes an op)


def c_float(x: float) -> str:
    return float(np.float32(x)).hex() + "f"


def stream_header(case: Case) -> str:
    s = case.stream
    n = min(s.code.size, MAX_OPS)
    config = ContactConfig.from_dict(case.config, case.name)
    sets = " ".join(
        f"(c).{k} = {c_float(v) if isinstance(v, float) else int(v)};"
        for k, v in vars(config).items()
    )
    return "\n".join(
        [
            f"/* {case.name}: written by bench/contact_firmware.py */",
            "#include <avr/pgmspace.h>",
            f"#define CONTACT_STREAM_N {n}",
            "static const uint8_t stream_op[] PROGMEM = {"
            + ",".join(str(int(x)) for x in s.code[:n])
            + "};",
            "static const uint32_t stream_t_ms[] PROGMEM = {"
            + ",".join(f"{int(x)}UL" for x in s.t_ms[:n])
            + "};",
            "static const float stream_kpa[] PROGMEM = {"
            + ",".join(c_float(x) for x in s.kpa[:n])
            + "};",
            f"#define STREAM_CONFIG(c) do {{ {sets} }} while (0)",
            "",
        ]
    )


def avr_size(elf: Path) -> tuple[int, int]:
    """(flash, static RAM) bytes."""
    out = subprocess.run(["avr-size", str(elf)], capture_output=True, text=True, check=True)
    text, data, bss = (int(x) for x in out.stdout.splitlines()[1].split()[:3])
    return text + data, data + bss


def symbol_size(elf: Path, name: str) -> int:
    out = subprocess.run(["avr-nm", "-S", str(elf)], capture_output=True, text=True, check=True)
    for line in out.stdout.splitlines():
        parts = line.split()
        if len(parts) == 4 and parts[3] == name:
            return int(parts[1], 16)
    raise LookupError(name)


def run_case(case: Case) -> None:
    fw = firmware_dir()
    build = fw / "build"
    build.mkdir(exist_ok=True)
    (build / "contact_stream.h").write_text(stream_header(case))
    subprocess.run(["make", "-s", "-C", str(fw), "contact-bench"], check=True)
    run = subprocess.run(
        [str(build / "contact-bench-emu"), str(build / "contact_bench.elf")],
        capture_output=True, text=True, check=True, timeout=600,
    )  # fmt: skip
    costs: list[int] = []
    decided_after: list[int] = []  # sample index of each decision
    rose: int | None = None
    for line in run.stdout.splitlines():
        kind, *values = line.split()  # simavr's own lines ("Loaded ...") are skipped
        if kind == "p" and values[1] == "1":
            rose = int(values[0])
        elif kind == "p" and rose is not None:
            costs.append(int(values[0]) - rose)
            rose = None
        elif kind == "d" and values[1] == "1":
            decided_after.append(len(costs) - 1)
        elif kind == "s" and values[1] != "done":
            raise RuntimeError(f"{case.name}: the MCU crashed at cycle {values[0]}")
    n = min(case.stream.code.size, MAX_OPS)
    played = Case(case.name, "", case.config, _head(case, n), {})
    host = run_c(ContactConfig.from_dict(case.config, case.name), played.stream)
    samples_ms = played.stream.t_ms[played.stream.code == SAMPLE]
    avr_ms = [int(samples_ms[i]) for i in decided_after]
    same = avr_ms == [e.t_ms for e in host.events]
    decision_costs = [costs[i] for i in decided_after] or [0]
    by_kind = ", ".join(f"{e.kind} {c}" for e, c in zip(host.events, decision_costs, strict=False))
    p99 = sorted(costs)[int(0.99 * len(costs))]
    print(
        f"  {case.name}: {len(costs)} samples, cycles per sample median "
        f"{statistics.median(costs):.0f}, p99 {p99}, max {max(costs)} "
        f"({max(costs) / F_CPU * 1e6:.0f} us); on a decision's sample: {by_kind}; "
        f"{len(avr_ms)} decisions, "
        f"{'the same samples as the host build' if same else f'AVR {avr_ms} vs host'}"
    )


def _head(case: Case, n: int):  # the first n ops, as the AVR played them
    s = case.stream
    return type(s)(s.code[:n], s.t_ms[:n], s.kpa[:n], s.marks)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--case", action="append", help="a table case (default: four)")
    args = ap.parse_args()
    cases = {c.name: c for c in load_cases()}
    names = args.case or list(CASES)
    print("== contact detector on the emulated ATmega2560 (cycles at 16 MHz; 16 000 = 1 ms)")
    for name in names:
        run_case(cases[name])
    build = firmware_dir() / "build"
    with_det = avr_size(build / "contact_bench.elf")
    bare = avr_size(build / "contact_bench_bare.elf")
    print(
        f"  cost: {with_det[0] - bare[0]} bytes of flash (contact.c and the libm it calls), "
        f"{with_det[1] - bare[1]} bytes of static RAM (sizeof(contact_t) = "
        f"{symbol_size(build / 'contact_bench.elf', 'detector')}, "
        f"{ContactDetector.HISTORY * 8} of it the onset history)"
    )


if __name__ == "__main__":
    main()
