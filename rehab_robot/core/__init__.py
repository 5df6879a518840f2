"""Pure numerics of rehab_robot. Nothing in this package imports rclpy, messages, files or commands."""
