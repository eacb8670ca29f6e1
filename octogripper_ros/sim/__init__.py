"""Simulated controller board: pneumatics, suckers, scene, and the pty it speaks through."""
