"""URDF of the 9-DOF exoskeleton generated from its DH table (Tsai et al., Table I; core/dh.py).

How standard DH maps to URDF. Row i is ``T_i = Rz(theta_i)·Tz(d_i)·Tx(a_i)·Rx(alpha_i)`` with
``theta_i = q_i + theta_c`` (revolute) or ``d_i = q_i + d_c`` (prismatic). Rz and Tz commute, so
``T_i = M_i(q_i) · C_i`` with the joint motion ``M_i`` (a turn about, or a slide along, z of DH frame
i−1) first and the constant part ``C_i = Rz(theta_c)·Tz(d_c)·Tx(a_i)·Rx(alpha_i)`` after it. A URDF
joint applies its origin first and its motion second, so joint i has origin ``C_{i−1}`` (identity for
joint 1), axis z, and its child link ``link<i>`` has the frame ``DH frame (i−1) · M_i(q_i)``: the
link starts at O_{i−1} and reaches O_i at ``C_i``. ``C`` is written exactly as URDF origin
``xyz = (a cos theta_c, a sin theta_c, d_c)``, ``rpy = (alpha, 0, theta_c)``.

Frames (all links): ``world`` (root) → ``base_link`` (DH frame 0, at ``geometry.base_xyz``) →
``link1`` … ``link8`` → ``link_v1``, ``link_v2`` (the fixed rows V1, V2) → ``link9``; fixed frames
``dh0`` … ``dh9``, ``dhV1``, ``dhV2`` (every DH frame, full pose), ``shoulder_pivot`` (DH frame 4,
O4), ``elbow_pivot`` (DH frame 6, O6), ``wrist_pivot`` (DH frame 7, O7), ``handle`` (DH frame 9) and
the force-sensor cuffs ``upper_arm_cuff`` / ``forearm_cuff`` (see :data:`CUFF_AXES`).
"""
from __future__ import annotations

import math

from . import inertia as rb
from . import urdf_xml as ux
from .dh import DHRow, ExoGeometry

#: What the cuff frames' axes mean (both cuffs): z along the segment, distal (shoulder→elbow on
#: the upper arm, elbow→wrist on the forearm); x in the arm plane, perpendicular to the segment, the
#: way the segment moves in flexion (shoulder flexion / elbow flexion), +z world at home; y = z × x,
#: +x world (to the patient's right) at home: horizontal abduction on the upper arm, external shoulder
#: rotation on the forearm (right arm, elbow flexed).
CUFF_AXES = 'z: along the segment (distal); x: flexion direction in the arm plane; y = z × x'


def _constant_part(row: DHRow) -> tuple[tuple[float, float, float], tuple[float, float, float]]:
    """(xyz, rpy) of C = Rz(theta_c)·Tz(d_c)·Tx(a)·Rx(alpha) for a URDF origin."""
    xyz = (row.a * math.cos(row.theta), row.a * math.sin(row.theta), row.d)
    return xyz, (row.alpha, 0.0, row.theta)


def _link_name(row: DHRow) -> str:
    return 'link' + (row.name if row.joint is not None else '_' + row.name.lower())


def _dh_frame_name(row_name: str) -> str:
    return 'dh' + row_name


def _body(row: DHRow, tip: tuple[float, float, float]) -> rb.Part:
    """Plausible mass distribution of the link that row ``row`` moves [kg, m] (in its link frame).

    Aluminium tubes from the link origin (O_{i−1}) to its tip (O_i), and Faulhaber-class motors
    with gearheads as solid cylinders at the joints they drive.
    """
    origin = (0.0, 0.0, 0.0)
    mid = tuple(t / 2 for t in tip)
    name = row.name
    if name == '1':    # carriage on the lifting column
        return rb.box(2.0, (0.20, 0.20, 0.15), origin)
    if name in ('2', '3', '4'):   # horizontal links of the shoulder carriage, motor at the joint
        tube_mass, motor_mass = {'2': (0.7, 1.0), '3': (0.7, 0.9), '4': (0.4, 1.1)}[name]
        return rb.combine([rb.cylinder(tube_mass, 0.03, 0.0, origin, tip),
                           rb.cylinder(motor_mass, 0.04, 0.12, origin)])
    if name == '5':    # shoulder elevation drive housing (zero-length DH link)
        return rb.cylinder(0.8, 0.045, 0.10, origin)
    if name == '6':    # robot upper arm: tube, cuff, elbow motor at O6
        return rb.combine([rb.cylinder(0.8, 0.025, 0.0, origin, tip),
                           rb.cylinder(0.2, 0.05, 0.06, mid),
                           rb.cylinder(0.5, 0.035, 0.10, tip)])
    if name == '7':    # robot forearm: tube, cuff, wrist motor at O7
        return rb.combine([rb.cylinder(0.5, 0.02, 0.0, origin, tip),
                           rb.cylinder(0.2, 0.045, 0.06, mid),
                           rb.cylinder(0.3, 0.025, 0.06, tip)])
    if name == '8':    # wrist bracket and the handle's motor
        return rb.combine([rb.cylinder(0.1, 0.015, 0.0, origin, tip),
                           rb.cylinder(0.2, 0.02, 0.05, tip)])
    if name == 'V1':   # U-link
        return rb.cylinder(0.1, 0.01, 0.0, origin, tip)
    if name == 'V2':   # U-link corner
        return rb.box(0.05, (0.03, 0.03, 0.03), origin)
    if name == '9':    # handle grip
        return rb.cylinder(0.15, 0.015, 0.0, origin, tip)
    raise ValueError(f'no body for DH row {name!r}')


def _visuals(row: DHRow, tip: tuple[float, float, float]) -> tuple[str, ...]:
    """What a viewer draws for a link: its tube from O_{i−1} to O_i and the housing of its joint."""
    radius, length = (0.04, 0.08) if row.joint is not None else (0.015, 0.03)   # joint drive or U-link corner
    housing = (ux.cylinder_visual((0.0, 0.0, 0.0), None, radius, length=length),)
    if sum(t * t for t in tip) < 1e-12:
        return housing
    return housing + (ux.cylinder_visual((0.0, 0.0, 0.0), tip, 0.02),)


def exo9_urdf(geometry: ExoGeometry) -> str:
    """The exoskeleton's URDF text for ``geometry`` (deterministic: same geometry, same bytes)."""
    rows = geometry.dh_rows()
    el: list[str] = [
        ux.link('world'),
        ux.link('base_link'),
        ux.joint('base_joint', 'fixed', 'world', 'base_link', xyz=geometry.base_xyz),
        ux.link(_dh_frame_name('0')),
        ux.joint('dh0_joint', 'fixed', 'base_link', _dh_frame_name('0')),
    ]
    parent = 'base_link'
    prev_xyz, prev_rpy = (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)
    tips: dict[str, tuple] = {}
    for row in rows:
        child = _link_name(row)
        xyz, rpy = _constant_part(row)
        body = _body(row, xyz)
        el.append(ux.link(child, ux.Inertial(mass=body.mass, com=body.com, inertia=body.inertia),
                          _visuals(row, xyz)))
        if row.joint is None:
            el.append(ux.joint(f'joint_{row.name.lower()}', 'fixed', parent, child,
                               xyz=prev_xyz, rpy=prev_rpy))
        else:
            lim = geometry.limits[row.joint]
            el.append(ux.joint(row.joint, 'prismatic' if row.prismatic else 'revolute', parent, child,
                               xyz=prev_xyz, rpy=prev_rpy,
                               limit=ux.Limit(lower=lim.lower, upper=lim.upper,
                                              velocity=lim.velocity, effort=lim.effort)))
        frame = _dh_frame_name(row.name)
        el.append(ux.link(frame))
        el.append(ux.joint(f'{frame}_joint', 'fixed', child, frame, xyz=xyz, rpy=rpy))
        tips[row.name] = (child, xyz, rpy)
        parent, prev_xyz, prev_rpy = child, xyz, rpy

    def fixed_frame(name: str, on_link: str, xyz, rpy=(0.0, 0.0, 0.0)) -> None:
        el.append(ux.link(name))
        el.append(ux.joint(f'{name}_joint', 'fixed', on_link, name, xyz=xyz, rpy=rpy))

    for name, row_name in (('shoulder_pivot', '4'), ('elbow_pivot', '6'), ('wrist_pivot', '7'),
                           ('handle', '9')):
        fixed_frame(name, *tips[row_name])
    # Upper-arm cuff: link6's z runs along the upper arm (O4 → O6 = (0, 0, d6)) and its x is the
    # arm-plane normal to it (x6), so the cuff keeps link6's axes.
    link6, tip6, _ = tips['6']
    fixed_frame('upper_arm_cuff', link6, tuple(t / 2 for t in tip6))
    # Forearm cuff: in link7 the forearm runs along +y (O6 → O7 = (0, a7, 0)) and x is the flexion
    # direction (−y7); Rx(−π/2) turns the cuff's z onto the forearm and keeps x.
    link7, tip7, _ = tips['7']
    fixed_frame('forearm_cuff', link7, tuple(t / 2 for t in tip7), (-math.pi / 2, 0.0, 0.0))
    comment = ('Generated by the command rehab-robot urdf from the DH table (rehab_robot/core/exo9_urdf.py). '
               f'Geometry: a2={geometry.a2!r} a3={geometry.a3!r} a4={geometry.a4!r} d6={geometry.d6!r} '
               f'a7={geometry.a7!r} a8={geometry.a8!r} aV1={geometry.aV1!r} d9={geometry.d9!r} [m]. '
               'Do not edit by hand.')
    return ux.robot('exo9', el, comment)
