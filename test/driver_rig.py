"""A driver on a simulated board and a user's node that watches it, for integration tests."""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager

from diagnostic_msgs.msg import DiagnosticStatus
from lifecycle_helpers import RosoutLog, change_state, set_parameter
from rclpy.node import Node
from ros_helpers import RIG_LINK, call, hardware_of, overrides, ros_context, sim_boards, spinning
from std_srvs.srv import Trigger
from test_driver_node import Probe
from visualization_msgs.msg import Marker

from octogripper_ros.nodes.driver_node import DriverNode

DRIVER = "/octogripper_driver"


def values(status: DiagnosticStatus) -> dict[str, str]:
    return {kv.key: kv.value for kv in status.values}


class Rig:
    def __init__(self, driver: DriverNode, probe: Probe) -> None:
        self.driver, self.probe, self.user = driver, probe, probe.node
        self.shapes: list[Marker] = []
        self.user.create_subscription(Marker, "arm_shape", self.shapes.append, 10)
        self.log = RosoutLog(self.user, "octogripper_driver")

    @property
    def board(self):
        return sim_boards(self.driver)[0].board

    def transition(self, name: str) -> bool:
        return change_state(self.user, DRIVER, name)

    def set(self, name: str, value: object) -> tuple[bool, str]:
        return set_parameter(self.user, DRIVER, name, value)

    def trigger(self, name: str) -> Trigger.Response:
        return call(self.user, Trigger, name, Trigger.Request())

    def counts(self) -> dict[str, int]:
        p = self.probe
        with p.lock:
            diags = sum(
                1 for a in p.diagnostics if any(s.name.startswith(f"{DRIVER}:") for s in a.status)
            )
            return {
                "inflation": len(p.inflation),
                "vacuum": len(p.vacuum),
                "diagnostics": diags,
                "arm_shape": len(self.shapes),
            }


@contextmanager
def driver_rig(**params: object) -> Iterator[Rig]:
    with ros_context() as context:
        driver = DriverNode(
            context=context,
            parameter_overrides=overrides(
                **{
                    "publish_rate_hz": 100.0,
                    "reconnect_period_s": 0.1,
                    **RIG_LINK,
                    **params,
                }
            ),
        )
        probe = Probe(Node("probe", context=context))
        try:
            with spinning(context, driver, probe.node):
                assert hardware_of(driver).wait_connected(5.0)
                yield Rig(driver, probe)
        finally:
            driver.close()
            driver.destroy_node()
            probe.node.destroy_node()
