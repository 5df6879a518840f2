"""What the process benchmarks share: a ROS domain of their own, and a process's CPU time."""
from __future__ import annotations

import os
from contextlib import contextmanager


@contextmanager
def private_domain():
    """(rclpy context, environment for child processes) on a freshly locked ROS_DOMAIN_ID, LOCALHOST only."""
    import rclpy

    from ..testing import DomainLock
    lock = DomainLock()
    env = dict(os.environ, ROS_DOMAIN_ID=str(lock.domain_id), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=lock.domain_id)
    try:
        yield context, env
    finally:
        rclpy.try_shutdown(context=context)
        lock.release()
