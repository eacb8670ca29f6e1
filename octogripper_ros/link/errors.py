"""The link's errors: each names the port and the cause, and says what to do about it."""

from __future__ import annotations

import errno


class LinkError(RuntimeError):
    """A link problem; the message names the port and says what to do about it."""


class LinkDown(LinkError):
    """A request not carried out: its connection was down when it was submitted, or went down
    before the board answered (the task machine's LinkLost is the driver's news of that)."""


class NoAnswer(LinkError):
    pass


class WrongDevice(LinkError):
    pass


class Superseded(LinkError):
    """A setpoint dropped because a VENT overtook it: it must never arrive after the vent."""


class RequestRefused(LinkError):
    def __init__(self, message: str, code: str) -> None:
        super().__init__(message)
        self.code = code


def describe_open_error(port: str, exc: BaseException, present: list[str] | None = None) -> str:
    """Turn an OS error from opening a port into advice a user can act on.

    `present` lists the serial ports that do exist, for a port that does not.
    """
    err, text = getattr(exc, "errno", None), str(exc)
    if err == errno.ENOENT or "No such file" in text:
        found = ", ".join(present) if present else "none"
        return (
            f"serial port {port} does not exist (ports present: {found}): check the cable and "
            "the 'port' parameter; a /dev/serial/by-id/... name stays the same across replugs"
        )
    if err in (errno.EACCES, errno.EPERM) or "Permission denied" in text:
        return (
            f"permission denied opening {port}: add your user to the 'dialout' group "
            "(sudo usermod -aG dialout $USER, then log in again)"
        )
    # pyserial's exclusive open fails with EAGAIN when another process holds the port's lock.
    if err in (errno.EBUSY, errno.EAGAIN) or "busy" in text.lower() or "lock" in text.lower():
        return f"serial port {port} is in use by another process: close it there first"
    return f"cannot open serial port {port}: {exc}"
