"""A session's task over time, tick by tick: hold the start pose, run the task, hold the end pose.

nodes.md's phases: for the first ``hold`` seconds (calibration_seconds + 0.5 in a session) the
patient rests and the desired arm pose is the task's start pose (status WAITING); then the task runs
(a circle, core.circle_task, or point-to-point reaches, core.reach_task; status RUNNING lap k/N);
after it the end pose is held (DONE). Time is counted in ticks of ``tick_ns`` [ns] from the first one, so
every value is a function of the tick number alone — the same on every run, whatever the clock did.

The elbow's redundancy is resolved as the circle task's ElbowStrategy says: FIXED_SWIVEL is a pure
function of time; MINIMUM_MOVEMENT depends on the previous pose, so the stream steps through every
tick in order (also ticks a late timer skipped), which keeps it a function of the tick number too.
"""
from __future__ import annotations

import enum
import math
import re
from dataclasses import dataclass

import numpy as np

from . import circle_task, human_arm, reach_task
from .circle_task import CircleTask, ElbowStrategy
from .errors import InvalidInput
from .reach_task import ReachTask

NS_PER_S = 1_000_000_000


class TaskPhase(enum.Enum):
    WAITING = 'waiting'
    RUNNING = 'running'
    DONE = 'done'


@dataclass(frozen=True, kw_only=True)
class TaskStatus:
    """Where the session's task is: phase and, while running, the lap under way (1 … laps)."""
    phase: TaskPhase
    lap: int
    laps: int

    def text(self) -> str:
        """'waiting', 'running lap k/N' or 'done' (the /task/status string)."""
        return f'running lap {self.lap}/{self.laps}' if self.phase is TaskPhase.RUNNING else self.phase.value


_RUNNING = re.compile(r'running lap (\d+)/(\d+)')


def parse_status(text: str) -> TaskStatus:
    """The TaskStatus of a /task/status string; InvalidInput if it is none of the three forms."""
    if text in ('waiting', 'done'):
        return TaskStatus(phase=TaskPhase(text), lap=0, laps=0)
    match = _RUNNING.fullmatch(text)
    if match is None or not 1 <= int(match[1]) <= int(match[2]):
        raise InvalidInput('task status', text, "must be 'waiting', 'running lap k/N' (1 ≤ k ≤ N) or 'done'")
    return TaskStatus(phase=TaskPhase.RUNNING, lap=int(match[1]), laps=int(match[2]))


@dataclass(frozen=True, kw_only=True)
class TaskSample:
    """The desired arm pose [m] (world), the wrist target's velocity [m/s] and the status at tick ``tick``."""
    tick: int
    time: float            # [s] since the first tick
    shoulder: np.ndarray
    elbow: np.ndarray
    wrist: np.ndarray      # = the wrist target (/task/target)
    wrist_velocity: np.ndarray
    status: TaskStatus


Task = CircleTask | ReachTask


def task_laps(task: Task) -> int:
    """Number of laps as an integer (a circle's fractional last lap counts as one)."""
    return max(1, math.ceil(task.laps - 1e-9))


def _wrist(task: Task, shoulder, t: float) -> tuple[np.ndarray, np.ndarray, int]:
    """Wrist target [m], its velocity [m/s] and the lap under way at task time ``t`` [s]."""
    if isinstance(task, CircleTask):
        pos, vel = circle_task.wrist_target(task, shoulder, [t])
        lap = math.floor(float(circle_task.phase(task, [t])[0][0]) / (2.0 * math.pi)) + 1
    else:
        pos, vel = reach_task.wrist_target(task, shoulder, [t])
        lap = reach_task.lap_of(task, t)
    return pos[0], vel[0], min(lap, task_laps(task))


class TaskStream:
    """The arm pose tick by tick for one task, arm and hold time (the only state: the last elbow)."""

    def __init__(self, task: Task, arm: human_arm.HumanArm, *, hold: float, tick_ns: int,
                 elbow: ElbowStrategy = ElbowStrategy.FIXED_SWIVEL, swivel: float = 0.0):
        """``hold`` [s] ≥ 0 before the task starts; ``tick_ns`` [ns] the sample period; ``swivel`` [rad]
        the elbow's swivel at the first pose (core.human_arm)."""
        if not 0.0 <= hold <= 3600.0:
            raise InvalidInput('hold', hold, 'must be within [0, 3600] s')
        if not (isinstance(tick_ns, int) and 100_000 <= tick_ns <= NS_PER_S):
            raise InvalidInput('tick_ns', tick_ns, 'must be an integer within [1e5, 1e9] ns')
        if not math.isfinite(swivel):
            raise InvalidInput('swivel', swivel, 'must be finite [rad]')
        self.task, self.arm, self.hold, self.tick_ns = task, arm, hold, tick_ns
        self.elbow_strategy, self.swivel = ElbowStrategy(elbow), swivel
        self.laps = task_laps(task)
        self._last_tick = -1
        self._elbow: np.ndarray | None = None
        self._last: TaskSample | None = None

    @property
    def end_time(self) -> float:
        """Time [s] from the first tick at which the task is done."""
        return self.hold + self.task.duration

    def sample(self, tick: int) -> TaskSample:
        """The sample of tick ``tick`` (≥ the last one asked for; asking again returns the same)."""
        if not (isinstance(tick, int) and tick >= self._last_tick):
            raise InvalidInput('tick', tick, f'must be an integer ≥ the last tick {self._last_tick}')
        if tick == self._last_tick:
            return self._last
        first = tick if self.elbow_strategy is ElbowStrategy.FIXED_SWIVEL else self._last_tick + 1
        for k in range(first, tick + 1):
            self._last = self._compute(k)
        self._last_tick = tick
        return self._last

    def _compute(self, tick: int) -> TaskSample:
        t = tick * self.tick_ns / NS_PER_S
        task_t = min(max(t - self.hold, 0.0), self.task.duration)
        wrist, velocity, lap = _wrist(self.task, self.arm.shoulder, task_t)
        if t < self.hold:
            status, velocity = TaskStatus(phase=TaskPhase.WAITING, lap=0, laps=self.laps), np.zeros(3)
        elif t - self.hold < self.task.duration:
            status = TaskStatus(phase=TaskPhase.RUNNING, lap=lap, laps=self.laps)
        else:
            status, velocity = TaskStatus(phase=TaskPhase.DONE, lap=self.laps, laps=self.laps), np.zeros(3)
        previous = self._elbow if self.elbow_strategy is ElbowStrategy.MINIMUM_MOVEMENT else None
        pose = human_arm.inverse(self.arm, wrist, previous_elbow=previous, swivel=self.swivel)
        self._elbow = np.asarray(pose.elbow)
        return TaskSample(tick=tick, time=t, shoulder=np.asarray(pose.shoulder), elbow=self._elbow,
                          wrist=np.asarray(wrist, float), wrist_velocity=velocity, status=status)
