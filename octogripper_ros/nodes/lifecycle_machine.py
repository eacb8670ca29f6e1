"""LifecycleMachine: what a lifecycle node needs of rclpy's state machine that rclpy (kilted)
has no public call for: the present state, and freeing the machine with the node.

rclpy keeps the state in `LifecycleNode._state_machine` and answers it only over the node's own
get_state service (what `ros2 lifecycle get` asks; rclpy's trigger_shutdown reads it from the
machine too). A node that asked its own service would wait on itself, so this is the one place
that reads the machine; test_driver_lifecycle.py holds it to what get_state answers.

Thread-safe: an I/O thread may ask while the executor frees the machine (reading a freed
machine crashes the process, so the two never overlap, and a freed one is 'finalized').
"""

from __future__ import annotations

import threading

from rclpy.lifecycle import LifecycleNode

FINALIZED = "finalized"


class LifecycleMachine:
    def __init__(self, node: LifecycleNode) -> None:
        self._machine = node._state_machine  # no public reader: see above
        self._lock = threading.Lock()
        self._freed = False

    @property
    def state(self) -> str:
        """The node's lifecycle state as get_state names it: 'unconfigured', 'inactive',
        'active', 'finalized', or a transition's ('configuring', 'errorprocessing', ...)."""
        with self._lock:
            if self._freed:
                return FINALIZED
            return str(self._machine.current_state[1])

    def free(self) -> None:
        """After the node's destroy_node: rclpy leaves the machine holding the node's handle
        until garbage collection, so a destroyed node lingered in the graph, services and all,
        for the next node of that name to collide with."""
        with self._lock:
            if not self._freed:
                self._freed = True
                self._machine.destroy_when_not_in_use()
