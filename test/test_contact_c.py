"""The firmware's contact detector (firmware/src/core/contact.c, host build) is the same detector
as task/contact.py: its header names the specification's settings, states, kinds and rules in
their order, its defaults are ContactConfig's, and on every case of the shared table it makes the
decisions the Python detector makes, by the same rules, within the case's tolerance."""

from __future__ import annotations

import ctypes
import re
from dataclasses import fields

import numpy as np
import pytest
from contact_ports import CConfig, c_library, run_c, run_python
from contact_table import SAMPLE, START, Case, Stream, check_agree, load_cases
from synthetic_vacuum import Step, first_order_levels

from octogripper_ros.emulated.paths import firmware_dir
from octogripper_ros.task.contact import (
    ContactConfig,
    ContactDetector,
    ContactEventKind,
    ContactRule,
    ContactState,
)

HEADER = (firmware_dir() / "src" / "core" / "contact.h").read_text()
LIB = c_library()
CASES = load_cases()


def c_struct(name: str) -> list[str]:
    body = re.search(r"typedef struct \{(.*?)\} " + name + ";", HEADER, re.DOTALL)
    assert body, name
    text = re.sub(r"/\*.*?\*/", "", body.group(1), flags=re.DOTALL)
    return re.findall(r"(\w+)\s*;", text)


def c_enum(prefix: str) -> list[str]:
    return [m.lower() for m in re.findall(prefix + r"([A-Z_]+)\b", HEADER)]


def test_the_header_names_the_specification() -> None:
    assert c_struct("contact_config_t") == [f.name for f in fields(ContactConfig)]
    assert [field[0] for field in CConfig._fields_] == [f.name for f in fields(ContactConfig)]
    assert c_enum("CONTACT_STATE_") == [s.value for s in ContactState]
    assert c_enum("CONTACT_EVENT_") == [k.value for k in ContactEventKind]
    assert c_enum("CONTACT_RULE_") == [r.value for r in ContactRule]
    history = re.search(r"#define CONTACT_HISTORY (\d+)", HEADER)
    assert history and int(history.group(1)) == ContactDetector.HISTORY


def test_the_defaults_are_contact_configs() -> None:
    c = CConfig()
    LIB.contact_config_default(ctypes.byref(c))
    for f in fields(ContactConfig):
        want = getattr(ContactConfig(), f.name)
        assert getattr(c, f.name) == pytest.approx(want, rel=1e-7), f.name


def test_a_setting_the_board_cannot_hold_is_refused() -> None:
    with pytest.raises(ValueError, match="seal_debounce_samples"):
        CConfig.of(ContactConfig(seal_debounce_samples=70_000))


@pytest.mark.parametrize("case", CASES, ids=[c.name for c in CASES])
def test_both_ports_decide_alike(case: Case) -> None:
    config = ContactConfig.from_dict(case.config, case.name)
    check_agree(case, run_python(config, case.stream), run_c(config, case.stream))


def grid_stream(t_s: np.ndarray, kpa: np.ndarray) -> Stream:
    t_ms = np.round(t_s * 1000).astype(np.int64)
    code = np.concatenate([[START], np.full(t_ms.size, SAMPLE)]).astype(np.uint8)
    return Stream(code, np.concatenate([[t_ms[0]], t_ms]), np.concatenate([[0.0], kpa]), {})


def test_random_lines_decide_alike() -> None:
    """Beyond the table: 40 lines drawn over the hardware's ranges (levels, time constants,
    offsets, noise up to 2 kPa, 100 Hz and 1 kHz), each with a touch and a slip."""
    rng = np.random.default_rng(77)
    case = Case("random", "", {}, grid_stream(np.zeros(1), np.zeros(1)), {})
    for i in range(40):
        rate = [100.0, 1000.0][i % 2]
        t = np.arange(round(6.0 * rate)) / rate
        open_kpa, sealed_kpa = rng.uniform(-65, -50), rng.uniform(-85, -72)
        tau = rng.uniform(0.003, 0.015)
        steps = [
            Step(0.0, open_kpa, rng.uniform(0.2, 0.4)),
            Step(rng.uniform(2.0, 3.5), sealed_kpa, tau),
            Step(rng.uniform(4.0, 5.5), open_kpa, tau),
        ]
        noise = rng.normal(0.0, rng.choice([0.1, 0.3, 2.0]), t.size)
        kpa = first_order_levels(t, steps) + rng.uniform(-1, 1) + noise
        stream = grid_stream(t, kpa)
        py, c = run_python(ContactConfig(), stream), run_c(ContactConfig(), stream)
        check_agree(case, py, c)
        assert len(py.events) >= 2, i  # every line decided something
