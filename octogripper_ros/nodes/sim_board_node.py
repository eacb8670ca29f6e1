"""sim_board_node: a simulated controller board on a pty at a stable path, as a ROS node.

The driver then opens `link_path` like any serial port (set the driver's `port` to it).
Fault injection for tests and demos (std_srvs/SetBool, private names):
  ~/cut_link  true = pull the cable (the port vanishes), false = plug it back in
  ~/freeze    true = the board stops answering and streaming, false = it resumes
"""

from __future__ import annotations

from typing import Any

from rclpy.node import Node
from std_srvs.srv import SetBool

from ..parameters import Param
from ..settings import SettingsError
from ..sim.factory import LINE_CHOICES, SimSettings, board_runner
from ..sim.grippers import FILL_TIME_S
from ..sim.scene import SceneError
from .common import check_no_unknown_parameters, declare_all, run_node

PARAMS = [
    Param("link_path", "/tmp/octogripper_sim/board", "symlink to the simulated board's pty"),
    Param("scene", "sheet", "scene name (config/scenes) or YAML path"),
    Param("gripper", "alpha_4_5", "gripper the board plays", choices=tuple(FILL_TIME_S)),
    Param("noise_kpa", 0.3, "sensor noise (standard deviation)", 0.0, 10.0),
    Param("lines", "INF+VAC", "lines this board carries", choices=tuple(LINE_CHOICES)),
]


class SimBoardNode(Node):
    def __init__(self, name: str = "octogripper_sim_board", **kwargs: Any) -> None:
        kwargs.setdefault("automatically_declare_parameters_from_overrides", True)
        super().__init__(name, **kwargs)
        v = declare_all(self, PARAMS)
        check_no_unknown_parameters(self, PARAMS)
        try:
            settings = SimSettings(v["scene"], v["gripper"], v["noise_kpa"], v["link_path"])
            self.runner = board_runner(settings, LINE_CHOICES[v["lines"]])
        except SceneError as exc:
            raise SettingsError(f"parameter 'scene': {exc}") from exc
        self.runner.start()
        self.create_service(SetBool, "~/cut_link", self._on_cut_link)
        self.create_service(SetBool, "~/freeze", self._on_freeze)
        self.get_logger().info(
            f"simulated board ({v['gripper']}, scene {v['scene']}) at {self.runner.link_path}"
        )

    def _on_cut_link(
        self, request: SetBool.Request, response: SetBool.Response
    ) -> SetBool.Response:
        if request.data:
            self.runner.cut_link()
        else:
            self.runner.restore_link()
        response.success, response.message = True, "link cut" if request.data else "link restored"
        return response

    def _on_freeze(self, request: SetBool.Request, response: SetBool.Response) -> SetBool.Response:
        self.runner.board.faults_injected.frozen = request.data
        response.success, response.message = True, "frozen" if request.data else "running"
        return response

    def end(self, why: str) -> None:
        """Stopped (run_node): a launch's Ctrl-C reaches the driver and this board at once; the
        board serves on until the driver has vented and closed the port (at most 2 s), so the
        stop is confirmed on the wire instead of 'link lost ... not vented'."""
        self.runner.linger_for_host()
        self.close()

    def close(self) -> None:
        self.runner.stop()


def main() -> int:
    return run_node(SimBoardNode)


if __name__ == "__main__":
    raise SystemExit(main())
