"""``python -m octogripper_ros.model`` runs the octogripper-model command."""

from octogripper_ros.model.cli import main

raise SystemExit(main())
