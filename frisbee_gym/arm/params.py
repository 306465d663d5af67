"""Segment data of the seven-segment throwing arm (Hummel 2003, Table 4-2 and App. C ``throw10.al``).

Everything here is a plain number (SI units) read from the thesis; where the OCR'd text is damaged or
silent, the choice made is stated next to the value. These numbers are baked into the generated
numeric code by :mod:`frisbee_gym.arm.derive`; change them there by editing this file and running
``python -m frisbee_gym.arm.derive``. Nothing in this module is mutable at run time.
"""

from __future__ import annotations

import math

from frisbee_gym.physics.disc import Disc
from frisbee_gym.physics.frames import rot_x, rot_y

# --- gravity (App. C: G = -9.8 along N3, N3 up) -------------------------------------------------
G = 9.8

# --- sternum, clavicle, scapula (App. C INPUTs; vectors in the named body's axes) ----------------
IJST = (2.75000000000000e-02, -2.42808751328559e-02, 1.21572654319408e-02)  # IJ -> sternum, THOR
# The OCR lost the name of one input line ("= 1.48380153659443E-01") next to "LCLAV = 0.5" and
# "CLAVCENTER = 0". Table 4-2 gives the clavicle length 0.15 m and its COM at 0.50 of it, so the
# lines are read as LCLAV = 0.14838 m, CLAVCENTER = 0.5.
LCLAV = 1.48380153659443e-01
CLAVCENTER = 0.5
RCLAV = 0.02
MASS_CLAV = 0.3135
ACAA = (2.34514357016476e-02, -2.14623357172765e-02, -1.89619885588770e-02)  # AC joint -> ang. acromion
ACTS = (-1.16526348249950e-01, -2.14623357172765e-02, -1.89619885588770e-02)  # AC joint -> TS
ACAI = (-1.29807027137128e-01, -2.14623357172765e-02, -1.30729736514540e-01)  # AC joint -> inf. angle
ACHH = (1.68273131171622e-02, 8.98723837185210e-03, -5.19034894409049e-02)  # AC joint -> humeral head
MASS_SCAP = 0.692

# --- arm (App. C; Table 4-2) ---------------------------------------------------------------------
LHUM = 0.345
HUMCENTER = 0.5275
MASS_HUMER = 1.72
IHUM = (0.00132, 0.01432, 0.01432)
LULNA = 0.27
LRAD = 0.27
ULNACENTER = 0.3926
RADCENTER = 0.3926
MASS_ULNA = 0.52
MASS_RADIUS = 0.52
IULNA = (0.00013, 0.00412, 0.00412)
IRAD = (0.00013, 0.00412, 0.00412)
LEAXIS = 0.0687  # elbow -> proximal radius, along the ulna's z axis
LWAXIS = 0.0573  # (unused by the printed code: the line that used it is cut off in the OCR)
LHAND = 0.11
HANDCENTER = 0.40
MASS_HAND = 0.46
IHAND = (0.00018, 0.00062, 0.00062)

# --- the disc, part of the hand until release (Table 4-2; App. A inertias) ----------------------
# The Ultrastar's numbers have one home, the defaults of frisbee_gym.physics.Disc (App. A); the arm
# carries the same disc it releases.
_ULTRASTAR = Disc()
MASS_DISC = _ULTRASTAR.mass
IA_DISC = _ULTRASTAR.Ia  # about the symmetry axis (the hand's z axis, the wrist flexion axis)
ID_DISC = _ULTRASTAR.Id  # about a diameter
DISC_DIAMETER = _ULTRASTAR.diameter
# Where and how the disc sits in the hand is not measured. Backhand grip: rim in the palm, thumb on
# top, so the disc plane is near the hand's x-y plane and its axis near the wrist flexion axis z_D
# (Table 4-2 lists the disc's 0.00235 inertia about z). The grip point (the rim) is on the palm,
# GRIP_POINT in hand axes; the centre is one radius from it in the disc plane. disc_params() below puts
# it across the hand, away from the palm: the first model ("rigid-grip" in frisbee_gym.arm.variants,
# which also places it along the hand, the default). The disc axis is tilted from z_D by
# GRIP_TILT = (about x_D, about y_D) rad, set so that the measured release posture and rates of
# Table 4-3 give a level disc (roll 0) at an angle of attack of 7.5 deg, the middle of the thesis's
# 0-15 deg (the first model's values; frisbee_gym.arm.variants.calibrate reproduces them and calibrates
# the other models).
GRIP_POINT = (0.06, 0.02, 0.0)
GRIP_TILT = (0.45306175674452515, -0.39108714548965723)  # (26.0, -22.4) deg
STANCE_DEG = 62.35006065734467  # the thrower turned anticlockwise so the measured release goes downrange


def grip_axes(tilt: tuple[float, float] = GRIP_TILT) -> tuple[tuple[float, ...], ...]:
    """Disc axes in hand axes, as columns (d1, d2, n): n = the disc's top normal, d1 along the hand."""
    R = (rot_x(tilt[0]) @ rot_y(tilt[1])).tolist()
    n = (R[0][2], R[1][2], R[2][2])
    d1 = (R[0][0], R[1][0], R[2][0])
    d2 = (R[0][1], R[1][1], R[2][1])
    return tuple(tuple(col[i] for col in (d1, d2, n)) for i in range(3))


def disc_offset(tilt: tuple[float, float] = GRIP_TILT,
                grip: tuple[float, ...] = GRIP_POINT) -> tuple[float, ...]:
    """Disc centre in hand axes: the grip point plus one radius along d2 (in the disc plane, off the palm)."""
    A = grip_axes(tilt)
    r = 0.5 * DISC_DIAMETER
    return tuple(grip[i] + r * A[i][1] for i in range(3))


def disc_params(tilt: tuple[float, float] = GRIP_TILT, grip: tuple[float, ...] = GRIP_POINT,
                mass: float = MASS_DISC, Ia: float = IA_DISC, Id: float = ID_DISC) -> tuple[float, ...]:
    """The generated code's disc inputs: (mass, centre (3), inertia I11 I22 I33 I12 I23 I31), hand axes."""
    A = grip_axes(tilt)
    d = (Id, Id, Ia)
    inertia = [[sum(A[i][k] * d[k] * A[j][k] for k in range(3)) for j in range(3)] for i in range(3)]
    o = disc_offset(tilt, grip)
    return (mass, *o, inertia[0][0], inertia[1][1], inertia[2][2], inertia[0][1], inertia[1][2],
            inertia[2][0])


# --- shoulder-complex angles (App. C "initialcalc.al" inputs, rad) --------------------------------
# theta1, theta2 (clavicle) and theta5 (scapula) follow the humerus by App. C's rate regressions
#   theta1' = Cp_Hy theta7' + Cp_Hz theta8'
#   theta2' = Ce_Hy theta7' + Ce_Hz theta8'
#   theta5' = Sl_Hy theta7' + Sl_Hz theta8' + Sl_Cy theta1' - Sl_Cz theta2'
# integrated from the App. C values at the reference humeral posture below (the posture at which
# initialcalc.al evaluated them is not printed: the release posture of Table 4-3 is used).
# theta3 (conoid ligament) and theta4, theta6 (two scapula-thorax contacts on the ellipsoid thorax)
# are held at their App. C values: the contact constraints are replaced by constants.
THETA1_0 = -0.3829
THETA2_0 = -0.109
THETA3_0 = 5.17416813525056e-03
THETA4_0 = 5.27271090588841e-01
THETA5_0 = -0.06859
THETA6_0 = -1.39799749848556e-01
REF_THETA7 = math.radians(3.0)
REF_THETA8 = math.radians(33.0)
CP_HY, CP_HZ = 0.12, 0.24
CE_HY, CE_HZ = 0.05, 0.12
SL_HY, SL_HZ, SL_CY, SL_CZ = 0.01, 0.22, 0.26, 0.9

# scapula: a right-triangle plate with legs |ANGACROM-TS| and |TS-INFANG| (App. C)
LEG1 = math.dist(ACAA, ACTS)
LEG2 = math.dist(ACTS, ACAI)
SCAP_COM = (-2.0 * LEG1 / 3.0, 0.0, -LEG2 / 3.0)
_TS = MASS_SCAP / 18.0
ISCAP = (_TS * LEG2 * LEG2, _TS * (LEG1 * LEG1 + LEG2 * LEG2), _TS * LEG1 * LEG1)
ISCAP31 = -_TS * LEG1 * LEG2 / 2.0
ICLAV = (
    0.5 * MASS_CLAV * RCLAV * RCLAV,
    MASS_CLAV / 12.0 * (3.0 * RCLAV * RCLAV + LCLAV * LCLAV),
    MASS_CLAV / 12.0 * (3.0 * RCLAV * RCLAV + LCLAV * LCLAV),
)


def shoulder_complex_angles(theta7: float, theta8: float) -> tuple[float, ...]:
    """(theta1..theta6) of the clavicle and scapula for humeral angles theta7, theta8 (rad)."""
    d7 = theta7 - REF_THETA7
    d8 = theta8 - REF_THETA8
    d1 = CP_HY * d7 + CP_HZ * d8
    d2 = CE_HY * d7 + CE_HZ * d8
    d5 = SL_HY * d7 + SL_HZ * d8 + SL_CY * d1 - SL_CZ * d2
    return (THETA1_0 + d1, THETA2_0 + d2, THETA3_0, THETA4_0, THETA5_0 + d5, THETA6_0)
