"""Thin rclpy wiring of the core: driver, simulated board and task nodes."""
