"""World position and Jacobian of a point fixed to a body of a Pinocchio model.

Used for the strap ends (core/cuffs.py) and the patient's elbow and wrist (core/patient.py).
Both need the data after ``pin.computeJointJacobians(model, data, q)`` (joint placements oMi and
the joint Jacobians at q).
"""
from __future__ import annotations

import numpy as np
import pinocchio as pin

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


def point_jacobian(model: pin.Model, data: pin.Data, joint: int, local: np.ndarray
                   ) -> tuple[np.ndarray, np.ndarray]:
    """(3×nv Jacobian [m/rad | m/m], world position [m]) of point ``local`` [m] of ``joint``'s body.

    The point's world velocity is ``J @ v``.
    """
    M = data.oMi[joint]
    r = M.rotation @ local
    J = pin.getJointJacobian(model, data, joint, _LWA)
    Jv, Jw = J[:3], J[3:]
    # v_p = v_o + ω × r: the angular columns crossed with r
    Jp = Jv + np.array([Jw[1] * r[2] - Jw[2] * r[1],
                        Jw[2] * r[0] - Jw[0] * r[2],
                        Jw[0] * r[1] - Jw[1] * r[0]])
    return Jp, M.translation + r
