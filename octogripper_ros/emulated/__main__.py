"""python -m octogripper_ros.emulated --link PATH: the firmware on simavr behind a pty."""

from .server import main

raise SystemExit(main())
