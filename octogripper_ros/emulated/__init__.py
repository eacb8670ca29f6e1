"""The reference firmware on an emulated ATmega2560, closed on the simulated pneumatics.

`EmulatedBoard` starts it in a process of its own and exposes the MCU's UART as a pty, which
the driver opens like any serial port (see docs/FIRMWARE.md).
"""

from .runner import EmulatedBoard, FirmwareNotBuilt

__all__ = ["EmulatedBoard", "FirmwareNotBuilt"]
