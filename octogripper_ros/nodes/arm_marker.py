"""The arm's bent inner line as an RViz marker, from a measured inflation (model level 3)."""

from __future__ import annotations

from geometry_msgs.msg import Point
from visualization_msgs.msg import Marker

from ..model.geometry import Design
from ..model.tables import bend, max_pressure_kpa


def arm_marker(design: Design, inflation_kpa: float) -> Marker:
    """A LINE_STRIP in metres (header left to the caller); raises ModelError if no shape."""
    kpa = min(max(inflation_kpa, 0.0), max_pressure_kpa(design))
    shape = bend(design, kpa)
    marker = Marker()
    marker.ns, marker.id = "arm", 0
    marker.type, marker.action = Marker.LINE_STRIP, Marker.ADD
    marker.scale.x = 0.004
    marker.color.r, marker.color.g, marker.color.b, marker.color.a = 0.9, 0.4, 0.3, 1.0
    marker.pose.orientation.w = 1.0
    marker.points = [
        Point(x=x / 1000.0, y=y / 1000.0, z=0.0) for x, y in shape.inner_line_xy_mm.tolist()
    ]
    return marker
