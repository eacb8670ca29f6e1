"""RIHS01 type hashes (REP-2011) from a written-out definition, without rosidl.

A second, independent implementation of what rosidl_generator_type_description computes at build
time, so a test can check a generated interface against its definition: a type is a name and a
list of (field name, field type); services and actions expand into the messages rosidl makes of
them (request/response/event; goal/result/feedback, send_goal/get_result services, feedback
message). The hash is SHA-256 over the JSON of the type and every type it references (sorted by
name), default values left out, JSON written with ', ' and ': ' separators, keys in this order.

Field types are written as in .msg files: `float64`, `bool`, `uint8[16]` (array),
`int32[]` (unbounded sequence), `pkg/msg/Name[<=1]` (bounded sequence), `pkg/msg/Name`.
"""

from __future__ import annotations

import hashlib
import json
import re

Fields = list[tuple[str, str]]

# FieldType ids of type_description_interfaces (.msg `char` is uint8, `byte` is octet).
_BASIC = {
    "int8": 2, "uint8": 3, "int16": 4, "uint16": 5, "int32": 6, "uint32": 7, "int64": 8,
    "uint64": 9, "float32": 10, "float64": 11, "char": 3, "bool": 15, "byte": 16,
    "string": 17, "wstring": 18,
}  # fmt: skip
_NESTED = 1
_ARRAY, _BOUNDED, _UNBOUNDED = 48, 96, 144  # added to the element's id
_FIELD = re.compile(r"^(?P<base>[\w/]+)(?:\[(?P<bound><=)?(?P<size>\d*)\])?$")


class Registry:
    """Individual type definitions by full name (`pkg/msg/Name`), and their RIHS01 hashes."""

    def __init__(self) -> None:
        self.types: dict[str, Fields] = {}
        # What every service and action refers to (builtin_interfaces, unique_identifier_msgs,
        # service_msgs), as their .msg files define them.
        self.message("builtin_interfaces/msg/Time", [("sec", "int32"), ("nanosec", "uint32")])
        self.message("unique_identifier_msgs/msg/UUID", [("uuid", "uint8[16]")])
        self.message(
            "service_msgs/msg/ServiceEventInfo",
            [
                ("event_type", "uint8"),
                ("stamp", "builtin_interfaces/msg/Time"),
                ("client_gid", "char[16]"),
                ("sequence_number", "int64"),
            ],
        )

    def message(self, name: str, fields: Fields) -> None:
        # An empty structure gets one placeholder member (IDL allows no empty struct).
        self.types[name] = list(fields) or [("structure_needs_at_least_one_member", "uint8")]

    def service(self, name: str, request: Fields, response: Fields) -> None:
        self.message(f"{name}_Request", request)
        self.message(f"{name}_Response", response)
        self.message(
            f"{name}_Event",
            [
                ("info", "service_msgs/msg/ServiceEventInfo"),
                ("request", f"{name}_Request[<=1]"),
                ("response", f"{name}_Response[<=1]"),
            ],
        )
        self.message(
            name,
            [
                ("request_message", f"{name}_Request"),
                ("response_message", f"{name}_Response"),
                ("event_message", f"{name}_Event"),
            ],
        )

    def action(self, name: str, goal: Fields, result: Fields, feedback: Fields) -> None:
        uuid, time = "unique_identifier_msgs/msg/UUID", "builtin_interfaces/msg/Time"
        self.message(f"{name}_Goal", goal)
        self.message(f"{name}_Result", result)
        self.message(f"{name}_Feedback", feedback)
        self.service(
            f"{name}_SendGoal",
            [("goal_id", uuid), ("goal", f"{name}_Goal")],
            [("accepted", "bool"), ("stamp", time)],
        )
        self.service(
            f"{name}_GetResult",
            [("goal_id", uuid)],
            [("status", "int8"), ("result", f"{name}_Result")],
        )
        self.message(
            f"{name}_FeedbackMessage", [("goal_id", uuid), ("feedback", f"{name}_Feedback")]
        )
        self.message(
            name,
            [
                ("goal", f"{name}_Goal"),
                ("result", f"{name}_Result"),
                ("feedback", f"{name}_Feedback"),
                ("send_goal_service", f"{name}_SendGoal"),
                ("get_result_service", f"{name}_GetResult"),
                ("feedback_message", f"{name}_FeedbackMessage"),
            ],
        )

    def type_hash(self, name: str) -> str:
        referenced: set[str] = set()
        pending = [name]
        while pending:
            for _, ftype in self.types[pending.pop()]:
                nested = _field_type(ftype)["nested_type_name"]
                if nested and nested not in referenced:
                    referenced.add(nested)
                    pending.append(nested)
        document = {
            "type_description": self._individual(name),
            "referenced_type_descriptions": [self._individual(n) for n in sorted(referenced)],
        }
        text = json.dumps(document, separators=(", ", ": "), ensure_ascii=True, allow_nan=False)
        return "RIHS01_" + hashlib.sha256(text.encode()).hexdigest()

    def _individual(self, name: str) -> dict:
        return {
            "type_name": name,
            "fields": [{"name": f, "type": _field_type(t)} for f, t in self.types[name]],
        }


def _field_type(text: str) -> dict:
    match = _FIELD.match(text)
    if match is None:
        raise ValueError(f"not a field type: {text!r}")
    base, bounded, size = match["base"], match["bound"], match["size"]
    nested = "/" in base
    type_id = _NESTED if nested else _BASIC[base]
    capacity = 0
    if match.group(0) != base:  # [..] present
        if bounded:
            type_id, capacity = type_id + _BOUNDED, int(size)
        elif size:
            type_id, capacity = type_id + _ARRAY, int(size)
        else:
            type_id += _UNBOUNDED
    return {
        "type_id": type_id,
        "capacity": capacity,
        "string_capacity": 0,
        "nested_type_name": base if nested else "",
    }
