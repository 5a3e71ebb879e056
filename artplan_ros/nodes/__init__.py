"""Thin rclpy nodes around the core library, one module per node."""
