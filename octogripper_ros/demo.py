"""make demo: the simulated gripper driven through the driver's own ROS interface.

Brings up driver_node on the simulated board (in this process, real rclpy and DDS on
localhost), switches the vacuum on, inflates to 250 kPa, vents, and prints what the pressures
did, as a user with `ros2 service call` and `ros2 topic echo` would see it.
"""

from __future__ import annotations

import threading
import time

import rclpy
from rclpy.executors import MultiThreadedExecutor
from rclpy.node import Node
from rclpy.qos import qos_profile_sensor_data
from sensor_msgs.msg import FluidPressure
from std_msgs.msg import Float64
from std_srvs.srv import SetBool, Trigger

from .nodes.common import confine_dds_to_localhost
from .nodes.driver_node import DriverNode

AMBIENT_PA = 101325.0


class User(Node):
    def __init__(self) -> None:
        super().__init__("demo_user")
        self.kpa = {"inflation": 0.0, "vacuum": 0.0}
        for line in self.kpa:
            self.create_subscription(
                FluidPressure,
                f"{line}_pressure",
                lambda m, line=line: self.kpa.__setitem__(
                    line, (m.fluid_pressure - AMBIENT_PA) / 1000.0
                ),
                qos_profile_sensor_data,
            )
        self.setpoint = self.create_publisher(Float64, "inflation_setpoint", 10)
        self.vacuum = self.create_client(SetBool, "set_vacuum")
        self.vent = self.create_client(Trigger, "vent")

    def call(self, client, request) -> str:
        client.wait_for_service(timeout_sec=5.0)
        done = threading.Event()
        future = client.call_async(request)
        future.add_done_callback(lambda _f: done.set())
        done.wait(5.0)
        result = future.result()
        return f"success={result.success} '{result.message}'"


def main() -> int:
    confine_dds_to_localhost()
    rclpy.init()
    driver, user = DriverNode(), User()
    executor = MultiThreadedExecutor(num_threads=4)
    executor.add_node(driver)
    executor.add_node(user)
    threading.Thread(target=executor.spin, daemon=True).start()
    try:
        if driver.hardware is None or not driver.hardware.wait_connected(5.0):
            print("driver did not connect to the simulated board")
            return 1
        t0 = time.monotonic()

        def show(label: str, seconds: float) -> None:
            end = time.monotonic() + seconds
            while time.monotonic() < end:
                time.sleep(0.25)
                print(
                    f"  t={time.monotonic() - t0:5.2f} s  inflation {user.kpa['inflation']:7.1f}"
                    f" kPa  vacuum {user.kpa['vacuum']:7.1f} kPa   ({label})"
                )

        print("driver up on the simulated board; pressures in kPa gauge")
        show("idle", 0.5)
        print("set_vacuum true ->", user.call(user.vacuum, SetBool.Request(data=True)))
        show("vacuum on: open suckers, then the sheet seals", 2.5)
        print("inflation_setpoint 250000 Pa")
        user.setpoint.publish(Float64(data=250_000.0))
        show("inflating", 1.0)
        print("inflation_setpoint 400000 Pa (outside the envelope)")
        user.setpoint.publish(Float64(data=400_000.0))
        show("refused, unchanged", 0.5)
        print(f"  driver: {driver.hardware.last_refusal}")
        print("vent ->", user.call(user.vent, Trigger.Request()))
        show("vented", 0.75)
        return 0
    finally:
        executor.shutdown(timeout_sec=2.0)
        driver.close()
        driver.destroy_node()
        user.destroy_node()
        rclpy.try_shutdown()


if __name__ == "__main__":
    raise SystemExit(main())
