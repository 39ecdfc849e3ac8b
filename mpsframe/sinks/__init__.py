"""Outputs: scheduled consumers of read-only frames (DESIGN §5).

Each optional dependency (rclpy, mcap, rerun) is imported lazily inside its own module,
so the core works without them.
"""
