"""The firmware's protocol core built for the host (firmware/build/libocto_core.so), via ctypes."""

from __future__ import annotations

import ctypes
from pathlib import Path

from octogripper_ros.emulated.paths import built
from octogripper_ros.link import wire as p

OUT_CAP = 1 << 16


def library(name: str = "libocto_core.so") -> ctypes.CDLL:
    """The core as built for the host; libocto_core_vac.so is a vacuum-only board."""
    lib = ctypes.CDLL(str(built(name)))
    lib.octo_decoder_new.restype = ctypes.c_void_p
    lib.octo_decoder_free.argtypes = [ctypes.c_void_p]
    lib.octo_decoder_feed.argtypes = [
        ctypes.c_void_p,
        ctypes.c_char_p,
        ctypes.c_size_t,
        ctypes.c_char_p,
        ctypes.c_size_t,
    ]
    lib.octo_decoder_feed.restype = ctypes.c_size_t
    lib.octo_decoder_stats.argtypes = [ctypes.c_void_p, ctypes.POINTER(ctypes.c_uint32)]
    lib.octo_board_new.restype = ctypes.c_void_p
    lib.octo_board_free.argtypes = [ctypes.c_void_p]
    lib.octo_board_receive.argtypes = [
        ctypes.c_void_p,
        ctypes.c_char_p,
        ctypes.c_size_t,
        ctypes.c_uint32,
        ctypes.c_char_p,
        ctypes.c_size_t,
    ]
    lib.octo_board_receive.restype = ctypes.c_size_t
    lib.octo_board_control.argtypes = [
        ctypes.c_void_p,
        ctypes.c_uint32,
        ctypes.c_float,
        ctypes.c_float,
    ]
    lib.octo_board_telemetry.argtypes = [
        ctypes.c_void_p,
        ctypes.c_uint32,
        ctypes.c_char_p,
        ctypes.c_size_t,
    ]
    lib.octo_board_telemetry.restype = ctypes.c_size_t
    lib.octo_board_contact.argtypes = [ctypes.c_void_p, ctypes.c_char_p, ctypes.c_size_t]
    lib.octo_board_contact.restype = ctypes.c_size_t
    lib.octo_board_sensor_fault.argtypes = [ctypes.c_void_p]
    lib.octo_board_target.argtypes = [ctypes.c_void_p]
    for name in ("octo_board_faults", "octo_board_status"):
        getattr(lib, name).argtypes = [ctypes.c_void_p]
        getattr(lib, name).restype = ctypes.c_uint8
    lib.octo_board_target.restype = ctypes.c_float
    return lib


class CDecoder:
    def __init__(self, lib: ctypes.CDLL) -> None:
        self.lib = lib
        self.handle = lib.octo_decoder_new()

    def __del__(self) -> None:
        self.lib.octo_decoder_free(self.handle)

    def feed(self, data: bytes) -> list[p.Frame]:
        out = ctypes.create_string_buffer(OUT_CAP)
        n = self.lib.octo_decoder_feed(self.handle, data, len(data), out, OUT_CAP)
        frames = []
        for line in out.raw[:n].decode("ascii").splitlines():
            seq, kind, *fields = line.split("\x1f")
            frames.append(p.Frame(int(seq), kind, tuple(fields)))
        return frames

    @property
    def stats(self) -> p.DecoderStats:
        values = (ctypes.c_uint32 * 4)()
        self.lib.octo_decoder_stats(self.handle, values)
        return p.DecoderStats(*values)


class CBoard:
    """The firmware's board logic with no MCU around it: requests in, answers out."""

    def __init__(self, lib: ctypes.CDLL) -> None:
        self.lib = lib
        self.handle = lib.octo_board_new()

    def __del__(self) -> None:
        self.lib.octo_board_free(self.handle)

    def receive(self, data: bytes, now_ms: int = 0) -> bytes:
        out = ctypes.create_string_buffer(OUT_CAP)
        n = self.lib.octo_board_receive(self.handle, data, len(data), now_ms, out, OUT_CAP)
        return out.raw[:n]

    def request(self, seq: int, kind: str, *fields: str, now_ms: int = 0) -> p.Frame:
        (answer,) = p.FrameDecoder().feed(
            self.receive(p.encode(p.Frame(seq, kind, fields)), now_ms)
        )
        return answer

    def control(self, now_ms: int, inflation_kpa: float = 0.0, vacuum_kpa: float = 0.0) -> None:
        """One control cycle at now_ms with these measurements."""
        self.lib.octo_board_control(self.handle, now_ms, inflation_kpa, vacuum_kpa)

    def telemetry(self, now_ms: int) -> list[p.Telemetry]:
        """The TEL frames the firmware's loop would send at now_ms."""
        out = ctypes.create_string_buffer(OUT_CAP)
        n = self.lib.octo_board_telemetry(self.handle, now_ms, out, OUT_CAP)
        return [p.Telemetry.from_frame(f) for f in p.FrameDecoder().feed(out.raw[:n])]

    def contact(self) -> list[p.Frame]:
        """The CON frames waiting (PROTOCOL.md section 15), as the firmware's loop sends them."""
        out = ctypes.create_string_buffer(OUT_CAP)
        n = self.lib.octo_board_contact(self.handle, out, OUT_CAP)
        return p.FrameDecoder().feed(out.raw[:n])

    def sensor_fault(self) -> None:
        """From now on the inflation sensor reads outside its range."""
        self.lib.octo_board_sensor_fault(self.handle)

    @property
    def faults(self) -> int:
        return self.lib.octo_board_faults(self.handle)

    @property
    def status(self) -> int:
        return self.lib.octo_board_status(self.handle)

    @property
    def target_kpa(self) -> float:
        """The ramped inflation target the pressure loop follows."""
        return self.lib.octo_board_target(self.handle)


def protocol_md() -> str:
    return (Path(__file__).resolve().parents[1] / "docs" / "PROTOCOL.md").read_text()
