"""`rehab-robot urdf`: write a robot's URDF (generated from the DH table / Arm2Params)."""
from __future__ import annotations

import sys
from pathlib import Path

HELP = 'write the URDF of the exoskeleton (exo9) or of the FEL 2-DOF arm (arm2)'


def add_arguments(parser) -> None:
    parser.add_argument('--robot', choices=('exo9', 'arm2'), default='exo9',
                        help='which robot (default exo9)')
    parser.add_argument('--geometry', metavar='FILE',
                        help='exo9 geometry YAML (default config/exo9_geometry.yaml)')
    parser.add_argument('--patient', metavar='FILE',
                        help='exo9 only: patient YAML; sets d6 (upper arm, 2 cm longer than the '
                             "patient's) and a7 (forearm, equal) to fit them")
    parser.add_argument('--out', metavar='FILE', help='write here instead of stdout')


def urdf_text(robot: str, geometry_file: str | None = None, patient_file: str | None = None) -> str:
    """The URDF text the command writes (used by the tests that guard the committed urdf/)."""
    from .. import config
    if robot == 'arm2':
        if geometry_file or patient_file:
            raise ValueError('--geometry and --patient apply to --robot exo9 only')
        from ..core.arm2_params import Arm2Params
        from ..core.arm2_urdf import arm2_urdf
        return arm2_urdf(Arm2Params())
    from ..core.exo9_urdf import exo9_urdf
    geometry = config.load_geometry(geometry_file)
    if patient_file:
        geometry = config.geometry_for_patient(config.load_patient(patient_file), geometry)
    return exo9_urdf(geometry)


def run(args) -> int:
    from ..core.errors import RehabRobotError
    try:
        text = urdf_text(args.robot, args.geometry, args.patient)
    except (RehabRobotError, ValueError) as exc:
        print(f'rehab-robot urdf: {exc}', file=sys.stderr)
        return 2
    if args.out:
        Path(args.out).write_text(text)
        print(f'wrote {args.out}', file=sys.stderr)
    else:
        sys.stdout.write(text)
    return 0
