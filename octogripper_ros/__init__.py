"""octogripper_ros: driver, task controller and simulated hardware for tapered soft grippers."""

__version__ = "0.1.0"
