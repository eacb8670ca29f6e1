"""The ports of the contact detector that the shared table runs: each takes a ContactConfig and a
table `Stream` and returns the `Outcome`. `python` is task/contact.py, the specification;
`firmware_core` is the firmware's firmware/src/core/contact.c, built for the host
(libocto_core.so)."""

from __future__ import annotations

import ctypes
from collections.abc import Callable
from dataclasses import asdict, fields

import numpy as np
from contact_table import SAMPLE, START, Decision, Outcome, Stream

from octogripper_ros.emulated.paths import built
from octogripper_ros.task.contact import (
    ContactConfig,
    ContactDetector,
    ContactEvent,
    ContactEventKind,
    ContactRule,
    ContactState,
    DetectorStats,
)


def _decision(e: ContactEvent) -> Decision:
    assert e.rule is not None, "the detector names the rule of every decision"
    return Decision(
        e.kind.value, e.rule.value, round(e.t * 1000.0), round(e.onset_t * 1000.0),
        e.baseline_kpa, e.level_kpa, e.delta_kpa, e.samples,
    )  # fmt: skip


def run_python(config: ContactConfig, stream: Stream) -> Outcome:
    det = ContactDetector(config)
    events = []
    for code, t_ms, kpa in zip(
        stream.code.tolist(), stream.t_ms.tolist(), stream.kpa.tolist(), strict=True
    ):
        if code == SAMPLE:
            ev = det.update(t_ms / 1000.0, kpa)
            if ev is not None:
                events.append(_decision(ev))
        elif code == START:
            det.start(t_ms / 1000.0)
        else:
            det.stop()
    stats = asdict(det.stats)
    return Outcome(
        events, det.state.value, det.baseline_kpa, det.noise_kpa, det.sealed_level_kpa,
        det.seal_threshold_kpa, stats,
    )  # fmt: skip


# ---- the firmware's port: firmware/src/core/contact.c in the host build, through ctypes -------
_C_TYPES: dict[type, type[ctypes.c_float | ctypes.c_bool | ctypes.c_uint16]] = {
    float: ctypes.c_float,
    bool: ctypes.c_bool,
    int: ctypes.c_uint16,
}
STATES = list(ContactState)  # contact.h's CONTACT_STATE_*, CONTACT_EVENT_*, CONTACT_RULE_*
KINDS = list(ContactEventKind)
RULES = list(ContactRule)


class CConfig(ctypes.Structure):
    """contact_config_t: ContactConfig's fields, in its order (test_contact_c.py reads the
    header and holds it to that)."""

    _fields_ = [
        (f.name, _C_TYPES[type(getattr(ContactConfig(), f.name))]) for f in fields(ContactConfig)
    ]

    @classmethod
    def of(cls, config: ContactConfig) -> CConfig:
        c = cls()
        for f in fields(ContactConfig):
            value = getattr(config, f.name)
            if isinstance(value, int) and not isinstance(value, bool) and not 0 < value < 2**16:
                raise ValueError(f"{f.name} {value} does not fit the board's uint16")
            setattr(c, f.name, value)
        return c


class CEvent(ctypes.Structure):
    _fields_ = [
        ("kind", ctypes.c_uint8),
        ("rule", ctypes.c_uint8),
        ("has_baseline", ctypes.c_bool),
        ("t_ms", ctypes.c_uint32),
        ("onset_ms", ctypes.c_uint32),
        ("baseline_kpa", ctypes.c_float),
        ("level_kpa", ctypes.c_float),
        ("delta_kpa", ctypes.c_float),
        ("samples", ctypes.c_uint32),
    ]


class CStats(ctypes.Structure):
    _fields_ = [(f.name, ctypes.c_uint32) for f in fields(DetectorStats)]


class CView(ctypes.Structure):
    _fields_ = [
        ("state", ctypes.c_uint8),
        ("has_baseline", ctypes.c_bool),
        ("has_noise", ctypes.c_bool),
        ("has_sealed_level", ctypes.c_bool),
        ("baseline_kpa", ctypes.c_float),
        ("noise_kpa", ctypes.c_float),
        ("sealed_level_kpa", ctypes.c_float),
        ("seal_threshold_kpa", ctypes.c_float),
        ("lost_rise_threshold_kpa", ctypes.c_float),
        ("stats", CStats),
    ]


def c_library() -> ctypes.CDLL:
    lib = ctypes.CDLL(str(built("libocto_core.so")))
    lib.octo_contact_new.argtypes = [ctypes.POINTER(CConfig)]
    lib.octo_contact_new.restype = ctypes.c_void_p
    lib.octo_contact_free.argtypes = [ctypes.c_void_p]
    lib.octo_contact_sizeof.restype = ctypes.c_size_t
    lib.octo_contact_run.argtypes = [
        ctypes.c_void_p, np.ctypeslib.ndpointer(np.uint8), np.ctypeslib.ndpointer(np.uint32),
        np.ctypeslib.ndpointer(np.float32), ctypes.c_size_t, ctypes.POINTER(CEvent),
        ctypes.c_size_t,
    ]  # fmt: skip
    lib.octo_contact_run.restype = ctypes.c_size_t
    lib.octo_contact_view.argtypes = [ctypes.c_void_p, ctypes.POINTER(CView)]
    lib.contact_config_default.argtypes = [ctypes.POINTER(CConfig)]
    return lib


class CDetector:
    """One contact_t in the host build."""

    def __init__(self, lib: ctypes.CDLL, config: ContactConfig) -> None:
        self.lib = lib
        self.handle = lib.octo_contact_new(ctypes.byref(CConfig.of(config)))

    def __del__(self) -> None:
        self.lib.octo_contact_free(self.handle)

    def play(self, stream: Stream) -> list[Decision]:
        code = np.ascontiguousarray(stream.code, dtype=np.uint8)
        t_ms = np.ascontiguousarray(stream.t_ms.astype(np.uint32))
        kpa = np.ascontiguousarray(stream.kpa, dtype=np.float32)
        cap = 4096
        out = (CEvent * cap)()
        n = self.lib.octo_contact_run(self.handle, code, t_ms, kpa, code.size, out, cap)
        assert n <= cap, f"{n} decisions, more than the {cap} a test takes"
        return [
            Decision(
                KINDS[e.kind].value, RULES[e.rule].value, e.t_ms, e.onset_ms,
                e.baseline_kpa if e.has_baseline else None, e.level_kpa, e.delta_kpa, e.samples,
            )
            for e in out[:n]
        ]  # fmt: skip

    def view(self) -> CView:
        v = CView()
        self.lib.octo_contact_view(self.handle, ctypes.byref(v))
        return v


_LIB: list[ctypes.CDLL] = []  # loaded on first use: a run without the host build skips it


def run_c(config: ContactConfig, stream: Stream) -> Outcome:
    if not _LIB:
        _LIB.append(c_library())
    det = CDetector(_LIB[0], config)
    events = det.play(stream)
    v = det.view()
    return Outcome(
        events, STATES[v.state].value, v.baseline_kpa if v.has_baseline else None,
        v.noise_kpa if v.has_noise else None,
        v.sealed_level_kpa if v.has_sealed_level else None, v.seal_threshold_kpa,
        {f.name: getattr(v.stats, f.name) for f in fields(DetectorStats)},
    )  # fmt: skip


PORTS: dict[str, Callable[[ContactConfig, Stream], Outcome]] = {
    "python": run_python,
    "firmware_core": run_c,
}
