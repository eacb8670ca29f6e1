"""driver_node's services: set_vacuum (std_srvs/SetBool), vent, clear_faults (std_srvs/Trigger).

They answer asynchronously: each callback awaits the board's answer as a coroutine, so the
single-threaded executor keeps publishing and serving meanwhile, and no callback ever waits on
the wire. They always exist and say why they refuse while the driver is not active (vent only
needs an open port: venting is always safe).
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable
from concurrent.futures import Future as ConcurrentFuture
from typing import Protocol

from rclpy.callback_groups import ReentrantCallbackGroup
from rclpy.node import Node
from rclpy.task import Future
from std_srvs.srv import SetBool, Trigger

from ..futures import then
from ..hardware import GripperHardware
from ..link import LinkError


class ServedDriver(Protocol):
    """What the services read of their driver (driver_node.DriverNode is one)."""

    @property
    def hardware(self) -> GripperHardware | None: ...

    @property
    def active(self) -> bool: ...

    @property
    def reported_state(self) -> str: ...


class DriverServices:
    def __init__(self, node: Node, driver: ServedDriver) -> None:
        """Serve on `node` what `driver` can do."""
        self.driver = driver
        # A service that awaits the board must not hold the node's default (mutually exclusive)
        # callback group: timers and subscriptions run meanwhile. The guard condition wakes the
        # executor when an answer arrives on an I/O thread, so the awaiting service resumes.
        group = ReentrantCallbackGroup()
        node.create_service(SetBool, "set_vacuum", self._on_set_vacuum, callback_group=group)
        node.create_service(Trigger, "vent", self._on_vent, callback_group=group)
        node.create_service(Trigger, "clear_faults", self._on_clear_faults, callback_group=group)
        self._wake = node.create_guard_condition(lambda: None, callback_group=group)

    async def _on_set_vacuum(
        self, request: SetBool.Request, response: SetBool.Response
    ) -> SetBool.Response:
        return await self._serve(response, lambda hw: hw.set_vacuum(request.data))

    async def _on_vent(
        self, _request: Trigger.Request, response: Trigger.Response
    ) -> Trigger.Response:
        return await self._serve(response, lambda hw: hw.vent(), needs_active=False)

    async def _on_clear_faults(
        self, _request: Trigger.Request, response: Trigger.Response
    ) -> Trigger.Response:
        return await self._serve(
            response, lambda hw: then(hw.clear_faults(), lambda names: f"cleared: {names}")
        )

    async def _serve(
        self,
        response: SetBool.Response | Trigger.Response,
        action: Callable[[GripperHardware], ConcurrentFuture[str]],
        needs_active: bool = True,
    ) -> SetBool.Response | Trigger.Response:
        """Answer a service: refused (saying the state) unless active, else the action's text
        or its error, once the board has answered."""
        hw, state = self.driver.hardware, self.driver.reported_state
        if hw is None or (needs_active and not self.driver.active):
            response.success = False
            todo = {
                "finalized": "it has shut down",
                "unconfigured": "configure and activate it first",
            }
            response.message = f"driver is {state}: {todo.get(state, 'activate it first')}"
            return response
        try:
            response.message = await self._answer(action(hw))
            response.success = True
        except LinkError as exc:
            response.success, response.message = False, str(exc)
        return response

    async def _answer(self, future: ConcurrentFuture[str]) -> str:
        """Await a future completed on an I/O thread, waking the executor when it is."""
        done: Future[None] = Future()

        def finished(_f: ConcurrentFuture[str]) -> None:
            done.set_result(None)
            with contextlib.suppress(Exception):  # the node may be gone by then
                self._wake.trigger()

        future.add_done_callback(finished)
        await done
        return future.result()
