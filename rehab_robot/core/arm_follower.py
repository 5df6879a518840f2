"""Active mode's redundancy resolution: the whole robot follows the arm pose the gated joints describe.

The EMG-gated impedance law (eq. 23, impedance.py) moves the joints the patient's muscles act on:
the heading (joint 4), the upper arm's elevation (joint 5) and the elbow (joint 7). On its own that
would swing the robot's upper arm about the robot shoulder pivot O4 while the patient's shoulder
stays where it is: the arms stop being parallel and the straps fight the motion. The paper's design
answers this with joints 1-4, which carry O4 to where eqs. 1-3 put it for the human pose
(O_rs = O_hs + l_hr·n̂ + (l_rse − l_hse)·û) — in passive mode the IK does it for the task's pose.

So in active mode the target joints are turned into the human arm pose they describe, with the
patient's shoulder where it is (fixed in `world`, the patient sits): the upper arm along the robot
upper arm (O4 → O6), the forearm along the robot forearm (O6 → O7), the patient's segment lengths.
The IK of that pose (ik.py, eqs. 1-17) gives all nine targets: the same arm directions, elbow
flexion and wrist, with the carriage (joints 1-4) and the humeral rotation (joint 6) where the IK
puts them for that pose. IncrementalFollower applies this to changes only (the robot is never pulled
into alignment without the patient's volition). A pose the IK refuses (singular, out of reach or
limits) is not followed: the previous target stays.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .dh import dh_frames
from .errors import InvalidInput, UnreachablePose
from .ik import IkSolver
from .joint_vector import joint_vector


@dataclass(frozen=True, kw_only=True)
class ArmFollower:
    """The IK of the arm pose a joint target describes, for a patient whose shoulder is at ``shoulder``.

    solver: the patient's IkSolver (robot geometry and segment lengths); shoulder: the patient's
    shoulder centre in `world` [m].
    """
    solver: IkSolver
    shoulder: tuple[float, float, float]
    _shoulder: np.ndarray = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        s = np.asarray(self.shoulder, dtype=float)
        if s.shape != (3,) or not np.all(np.isfinite(s)):
            raise InvalidInput('shoulder', self.shoulder, 'must be three finite numbers [m]')
        object.__setattr__(self, '_shoulder', s)

    @classmethod
    def for_patient(cls, geometry, patient) -> 'ArmFollower':
        """The follower for a PatientProfile (segment lengths, shoulder position) on ``geometry``."""
        return cls(solver=IkSolver.for_patient(geometry, patient), shoulder=patient.shoulder_position)

    def arm_pose(self, q) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Shoulder, elbow, wrist [m] of the human arm aligned with the robot at joints ``q`` [m | rad]:
        the upper arm along O4 → O6, the forearm along O6 → O7, the patient's segment lengths."""
        q = joint_vector('q', q)
        frames = dh_frames(self.solver.geometry, q)
        o4, o6, o7 = (frames[k][:3, 3] for k in ('4', '6', '7'))
        upper, fore = o6 - o4, o7 - o6
        elbow = self._shoulder + self.solver.upper_arm_length * upper / np.linalg.norm(upper)
        wrist = elbow + self.solver.forearm_length * fore / np.linalg.norm(fore)
        return self._shoulder.copy(), elbow, wrist

    def resolve(self, q, previous=None) -> np.ndarray:
        """All nine joint targets [m | rad] for the arm pose that ``q`` describes (module docstring).

        ``previous`` (the last resolved target) keeps the IK's branch and 2π continuity. Raises the
        IK's UnreachablePose / InvalidInput when that pose has no robot configuration.
        """
        q = joint_vector('q', q)
        shoulder, elbow, wrist = self.arm_pose(q)
        # joint8 = −wrist flexion, joint9 = pronation (ik.py): the wrist keeps its target
        solved = self.solver.solve(shoulder, elbow, wrist, None if previous is None else tuple(previous),
                                   wrist_flexion=-float(q[7]), pronation=float(q[8]))
        return np.asarray(solved, dtype=float)


class IncrementalFollower:
    """Active mode's use of an ArmFollower: the robot follows *changes* of the arm pose.

    Each step adds IK(pose(target)) − IK(pose(previous)) to the previous target, so the joints the
    movements gate keep the impedance law's values (the IK reproduces them) and the carriage and
    humeral rotation move as the arm pose changes — and a robot not exactly aligned with the
    patient's shoulder when active mode starts is not pulled into alignment: without the patient's
    volition nothing moves. ``reset`` when active mode starts.
    """

    def __init__(self, follower: ArmFollower):
        self.follower = follower
        self._base: np.ndarray | None = None   # IK of the previous target's arm pose

    def reset(self) -> None:
        """Forget the previous target (active mode starts)."""
        self._base = None

    def step(self, target, previous) -> np.ndarray:
        """The followed target [m | rad] for the impedance law's ``target``, the last one ``previous``.

        A pose the IK refuses is not followed: ``previous`` (target outside the IK's reach) or
        ``target`` itself (the previous pose has no IK: the gated joints move, the rest hold).
        """
        target, previous = joint_vector('target', target), joint_vector('previous', previous)
        try:
            if self._base is None:
                self._base = self.follower.resolve(previous)
        except (UnreachablePose, InvalidInput):
            return target
        try:
            resolved = self.follower.resolve(target, self._base)
        except (UnreachablePose, InvalidInput):
            return previous
        followed = previous + (resolved - self._base)
        self._base = resolved
        return followed
