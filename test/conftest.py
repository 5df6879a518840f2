"""Shared pytest configuration."""
import os

# Never let a test graph hear another graph on this machine.
os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
