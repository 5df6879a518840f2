"""Real-time scheduling of a node's process: SCHED_FIFO for every thread, as ros2_control does for its loop.

On a 2-core machine running eight Python processes, the loop's nodes (simulator, controller, force
driver) otherwise wait behind the recorder and the others for a CFS time slice: measured without it,
/joint_commands came 4 ms (p50) to 120 ms (p99) after the /joint_states they answer, and the joint
loops oscillated under that delay. With SCHED_FIFO they run as soon as their message is in.

Every thread of the process is switched, not only the calling one: the DDS receive threads that wake
the executor were started by ``rclpy.init`` before any parameter could be read, and threads started
later inherit the policy of the thread that starts them. The kernel's RT throttling
(``/proc/sys/kernel/sched_rt_runtime_us``, 95 % by default) keeps a runaway FIFO thread from taking a
whole machine.
"""
from __future__ import annotations

import os
from pathlib import Path

#: SCHED_FIFO priorities are 1 (lowest) … 99; 0 means "leave the normal scheduler".
MAX_PRIORITY = 99


def set_fifo_priority(priority: int, *, tasks: Path = Path('/proc/self/task')) -> str | None:
    """Put every thread of this process under SCHED_FIFO at ``priority`` (1-99; 0: do nothing).

    Returns None when done (or nothing to do), else why the kernel refused (no CAP_SYS_NICE / RLIMIT_RTPRIO,
    or not Linux): the caller warns and runs on the normal scheduler, slower but correct.
    """
    if not 0 <= priority <= MAX_PRIORITY:
        raise ValueError(f'SCHED_FIFO priority {priority!r} must be within [0, {MAX_PRIORITY}]')
    if priority == 0:
        return None
    if not hasattr(os, 'sched_setscheduler'):
        return 'this platform has no sched_setscheduler'
    param = os.sched_param(priority)
    try:
        for tid in sorted(int(t.name) for t in tasks.iterdir()):
            try:
                os.sched_setscheduler(tid, os.SCHED_FIFO, param)
            except ProcessLookupError:
                continue                     # the thread ended meanwhile
    except PermissionError as exc:
        return f'SCHED_FIFO refused ({exc.strerror}): needs CAP_SYS_NICE or an RLIMIT_RTPRIO ≥ {priority}'
    except OSError as exc:
        return f'SCHED_FIFO failed: {exc}'
    return None


def fifo_priority(pid: int = 0) -> int:
    """The SCHED_FIFO priority of thread/process ``pid`` (0: this one), 0 if it is not under SCHED_FIFO."""
    if os.sched_getscheduler(pid) != os.SCHED_FIFO:
        return 0
    return os.sched_getparam(pid).sched_priority
