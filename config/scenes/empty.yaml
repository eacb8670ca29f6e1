# Nothing under the gripper: the suckers never seal, the vacuum stays at its open level.
name: empty
description: no object
object: null
