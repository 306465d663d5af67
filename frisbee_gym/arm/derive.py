"""Kane's-method derivation of the throwing arm (Hummel 2003, Ch. 4 and App. C ``throw10.al``).

Run ``python -m frisbee_gym.arm.derive`` to regenerate ``_generated_arm.py`` (about 15 minutes on a busy
2-core machine: ``kanes_equations`` 3-4 min, common-subexpression elimination the rest).
The generated module is committed; the package never imports sympy at run time.

Model (App. C, with the simplifications stated in :mod:`frisbee_gym.arm.params`):

* N inertial: x downrange, y left, z up (App. C: ``y_N = z_N x x_N``; the public frame of the flight core).
* THOR: body 3-2-1 rotation (phi1 twist, phi2 lateral bend, phi3 extension) from N, its origin IJ at
  QTHOR; all nine torso quantities (angles, rates, accelerations) and the IJ path are *specified*.
* CLAV: body 3-2-1 (theta1, theta2, theta3) from THOR at the sternum; SCAP: body 3-2-1 (theta4..6)
  from THOR, origin the AC joint at the clavicle's end. theta1,2,5 follow theta7,8 by App. C's
  regression; theta3,4,6 are constants (they replace the conoid and scapula-thorax contacts).
* HUMER: body 3-2-1 (theta7 horizontal adduction, theta8 adduction, theta9 external rotation) from THOR
  at the humeral head HH (fixed in SCAP).
* ULNA: simple rotation theta10 (elbow flexion) about z_H at the elbow.
* RADIUS: simple rotation theta11 (pronation) about the unit vector from the distal ulna to the proximal
  radius (fixed in ULNA; 14.3 deg off x_U).
* HAND (+ disc): simple rotation theta12 (wrist flexion) about z_R at the wrist.
* Joint torques (App. C ``SHOULDERTORQUE> = HMAG1*HUMER1> + HMAG2*HUMER2> + HMAG3*HUMER3>``, elbow
  ``EMAG3*ULNA3>``, forearm ``EMAG1*PSaxis>``, wrist ``WMAG3*RADIUS3>``) act between adjacent bodies.
  ``tau = (HMAG3, HMAG2, HMAG1, EMAG3, EMAG1, WMAG3)``, ordered like theta7..theta12.

Generalized speeds are the joint rates, ``u = q'`` with ``q = (theta7..theta12)``, so the equations read
``M(q) u' = F(q, u, torso, tau)``.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import sympy as sm
import sympy.physics.mechanics as me

from frisbee_gym.arm import params as P

OUT = Path(__file__).with_name("_generated_arm.py")
# torso inputs: 3-2-1 angles; angular velocity and acceleration on THOR axes; IJ position, velocity,
# acceleration on N axes (kinematics.torso_state fills them from the specified profiles)
TOR_NAMES = (
    "phi1 phi2 phi3 wt1 wt2 wt3 dwt1 dwt2 dwt3 "
    "qx qy qz dqx dqy dqz ddqx ddqy ddqz"
).split()
POINT_NAMES = ("IJ", "STERNUM", "ACCLAV", "HH", "ELBOW", "PROXRAD", "DISULNA", "WRIST", "KNUCKLE", "DISC")


def build() -> dict:
    """Set the model up in sympy and return everything the code generator needs."""
    t = me.dynamicsymbols._t
    q = me.dynamicsymbols("q7:13")
    u = me.dynamicsymbols("u7:13")
    phi = me.dynamicsymbols("phi1:4")
    wt = me.dynamicsymbols("wthor1:4")  # torso angular velocity on THOR axes (specified)
    qt = me.dynamicsymbols("qthor1:4")
    vt = me.dynamicsymbols("vthor1:4")  # IJ velocity on N axes (specified)
    tau = sm.symbols("tau0:6")

    N = me.ReferenceFrame("N")
    THOR = N.orientnew("THOR", "Body", phi, "321")
    # The torso's rates enter only through its angular velocity (and its derivative); giving those as
    # specified symbols instead of phi' keeps the expressions small. kinematics.torso_state computes
    # them from phi, phi', phi'' (body 3-2-1 kinematics).
    THOR.set_ang_vel(N, wt[0] * THOR.x + wt[1] * THOR.y + wt[2] * THOR.z)
    d7 = q[0] - P.REF_THETA7
    d8 = q[1] - P.REF_THETA8
    th1 = P.THETA1_0 + P.CP_HY * d7 + P.CP_HZ * d8
    th2 = P.THETA2_0 + P.CE_HY * d7 + P.CE_HZ * d8
    th5 = (P.THETA5_0 + P.SL_HY * d7 + P.SL_HZ * d8 + P.SL_CY * (th1 - P.THETA1_0)
           - P.SL_CZ * (th2 - P.THETA2_0))
    CLAV = THOR.orientnew("CLAV", "Body", (th1, th2, P.THETA3_0), "321")
    SCAP = THOR.orientnew("SCAP", "Body", (P.THETA4_0, th5, P.THETA6_0), "321")
    HUMER = THOR.orientnew("HUMER", "Body", (q[0], q[1], q[2]), "321")
    ULNA = HUMER.orientnew("ULNA", "Axis", (q[3], HUMER.z))
    ps_raw = P.LEAXIS * ULNA.z - P.LULNA * ULNA.x
    ps_axis = ps_raw.normalize()
    RADIUS = ULNA.orientnew("RADIUS", "Axis", (q[4], ps_axis))
    HAND = RADIUS.orientnew("HAND", "Axis", (q[5], RADIUS.z))
    qd_to_u = {q[i].diff(t): u[i] for i in range(6)}
    for fr in (CLAV, SCAP, HUMER, ULNA, RADIUS, HAND):
        fr.set_ang_vel(N, fr.ang_vel_in(N).subs(qd_to_u))

    def vec(frame, c):
        return c[0] * frame.x + c[1] * frame.y + c[2] * frame.z

    O = me.Point("O")
    O.set_vel(N, 0)
    IJ = O.locatenew("IJ", qt[0] * N.x + qt[1] * N.y + qt[2] * N.z)
    IJ.set_vel(N, vt[0] * N.x + vt[1] * N.y + vt[2] * N.z)

    def at(parent, name, frame, r):
        pt = parent.locatenew(name, r)
        pt.v2pt_theory(parent, N, frame)
        return pt

    STERNUM = at(IJ, "STERNUM", THOR, vec(THOR, P.IJST))
    ACCLAV = at(STERNUM, "ACCLAV", CLAV, P.LCLAV * CLAV.x)
    CLAVO = at(STERNUM, "CLAVO", CLAV, P.LCLAV * P.CLAVCENTER * CLAV.x)
    SCAPO = at(ACCLAV, "SCAPO", SCAP, vec(SCAP, P.SCAP_COM))
    HH = at(ACCLAV, "HH", SCAP, vec(SCAP, P.ACHH))
    HUMERO = at(HH, "HUMERO", HUMER, P.LHUM * P.HUMCENTER * HUMER.x)
    ELBOW = at(HH, "ELBOW", HUMER, P.LHUM * HUMER.x)
    ULNAO = at(ELBOW, "ULNAO", ULNA, P.LULNA * P.ULNACENTER * ULNA.x)
    PROXRAD = at(ELBOW, "PROXRAD", ULNA, P.LEAXIS * ULNA.z)
    DISULNA = at(ELBOW, "DISULNA", ULNA, P.LULNA * ULNA.x)
    RADIUSO = at(PROXRAD, "RADIUSO", RADIUS, P.LRAD * P.RADCENTER * RADIUS.x)
    WRIST = at(PROXRAD, "WRIST", RADIUS, P.LRAD * RADIUS.x)
    HANDO = at(WRIST, "HANDO", HAND, P.LHAND * P.HANDCENTER * HAND.x)
    KNUCKLE = at(WRIST, "KNUCKLE", HAND, P.LHAND * HAND.x)
    # The disc's mass, centre (hand axes) and inertia (hand axes) stay symbols: the grip is a run-time input.
    dm = sm.Symbol("disc_m")
    do = sm.symbols("disc_o1:4")
    dI = sm.symbols("disc_I11 disc_I22 disc_I33 disc_I12 disc_I23 disc_I31")
    DISCO = at(WRIST, "DISCO", HAND, vec(HAND, do))

    kd = [q[i].diff(t) - u[i] for i in range(6)]

    def inertia(frame, diag, i31=0.0):
        return me.inertia(frame, diag[0], diag[1], diag[2], 0, 0, i31)

    bodies = [
        me.RigidBody("clav", CLAVO, CLAV, P.MASS_CLAV, (inertia(CLAV, P.ICLAV), CLAVO)),
        me.RigidBody("scap", SCAPO, SCAP, P.MASS_SCAP, (inertia(SCAP, P.ISCAP, P.ISCAP31), SCAPO)),
        me.RigidBody("humer", HUMERO, HUMER, P.MASS_HUMER, (inertia(HUMER, P.IHUM), HUMERO)),
        me.RigidBody("ulna", ULNAO, ULNA, P.MASS_ULNA, (inertia(ULNA, P.IULNA), ULNAO)),
        me.RigidBody("radius", RADIUSO, RADIUS, P.MASS_RADIUS, (inertia(RADIUS, P.IRAD), RADIUSO)),
        me.RigidBody("hand", HANDO, HAND, P.MASS_HAND, (inertia(HAND, P.IHAND), HANDO)),
        me.RigidBody("disc", DISCO, HAND, dm, (me.inertia(HAND, *dI), DISCO)),
    ]
    shoulder = tau[2] * HUMER.x + tau[1] * HUMER.y + tau[0] * HUMER.z
    loads = [(b.masscenter, -P.G * b.mass * N.z) for b in bodies]
    loads += [
        (HUMER, shoulder),
        (THOR, -shoulder),
        (ULNA, tau[3] * ULNA.z),
        (HUMER, -tau[3] * ULNA.z),
        (RADIUS, tau[4] * ps_axis),
        (ULNA, -tau[4] * ps_axis),
        (HAND, tau[5] * RADIUS.z),
        (RADIUS, -tau[5] * RADIUS.z),
    ]
    t0 = time.perf_counter()
    kane = me.KanesMethod(N, q_ind=q, u_ind=u, kd_eqs=kd)
    kane.kanes_equations(bodies, loads)
    print(f"kanes_equations: {time.perf_counter() - t0:.1f} s", file=sys.stderr)
    M = kane.mass_matrix
    F = kane.forcing

    # Energies (for the conservation test) and the joint map J: w_rel = J u (power = tau . J u).
    ke = sum(b.kinetic_energy(N) for b in bodies)
    pe = sum(P.G * b.mass * b.masscenter.pos_from(O).dot(N.z) for b in bodies)
    w_ht = HUMER.ang_vel_in(THOR).subs(qd_to_u)
    J = sm.Matrix([[w_ht.dot(HUMER.z).diff(uj) for uj in u],
                   [w_ht.dot(HUMER.y).diff(uj) for uj in u],
                   [w_ht.dot(HUMER.x).diff(uj) for uj in u]])
    pts = [IJ, STERNUM, ACCLAV, HH, ELBOW, PROXRAD, DISULNA, WRIST, KNUCKLE, DISCO]
    pos = [p.pos_from(O).to_matrix(N) for p in pts]
    vdisc = DISCO.vel(N).to_matrix(N)
    R_NH = N.dcm(HAND)  # columns: hand axes in N
    w_hand = HAND.ang_vel_in(N).to_matrix(N)

    # numeric stand-ins for the time functions
    tor = sm.symbols(" ".join(TOR_NAMES))
    qs = sm.symbols("q0:6")
    us = sm.symbols("u0:6")
    sub = {}
    for i in range(3):
        sub[wt[i].diff(t)] = tor[6 + i]
        sub[vt[i].diff(t)] = tor[15 + i]
    for i in range(6):
        sub[u[i].diff(t)] = sm.Symbol(f"ud{i}")
    sub2 = {}
    for i in range(3):
        sub2[phi[i]] = tor[i]
        sub2[wt[i]] = tor[3 + i]
        sub2[qt[i]] = tor[9 + i]
        sub2[vt[i]] = tor[12 + i]
    for i in range(6):
        sub2[q[i]] = qs[i]
        sub2[u[i]] = us[i]

    def num(e):
        return sm.sympify(e).xreplace(sub).xreplace(sub2)

    return dict(
        M=M.applyfunc(num), F=F.applyfunc(num), ke=num(ke), pe=num(pe), J=J.applyfunc(num),
        pos=[p.applyfunc(num) for p in pos], vdisc=vdisc.applyfunc(num), R=R_NH.applyfunc(num),
        w_hand=w_hand.applyfunc(num), qs=qs, us=us, tor=tor, tau=tau,
    )


def _code(expr) -> str:
    from sympy.printing.pycode import PythonCodePrinter

    return PythonCodePrinter({"fully_qualified_modules": False, "standard": "python3"}).doprint(expr)


def _function(name: str, args: str, header: list[str], outputs: list[tuple[str, object]]) -> list[str]:
    """One jitted function: cse over all outputs, then assignments into the output arrays."""
    exprs = [e for _, e in outputs]
    reps, red = sm.cse(exprs, symbols=sm.numbered_symbols("x"), optimizations="basic")
    lines = ["", "", "@njit(cache=True, nogil=True)", f"def {name}({args}):"]
    lines += ["    " + h for h in header]
    for s, e in reps:
        lines.append(f"    {s} = {_code(e)}")
    for (target, _), e in zip(outputs, red, strict=True):
        lines.append(f"    {target} = {_code(e)}")
    lines.append("    return None")
    return lines


def generate(path: Path = OUT) -> Path:
    t0 = time.perf_counter()
    d = build()
    print(f"kane: {time.perf_counter() - t0:.1f} s", file=sys.stderr)
    unpack = (
        [f"q{i} = q[{i}]" for i in range(6)]
        + [f"u{i} = u[{i}]" for i in range(6)]
        + [f"{n} = tor[{i}]" for i, n in enumerate(TOR_NAMES)]
    )
    taus = [f"tau{i} = tau[{i}]" for i in range(6)]
    dnames = ["disc_m", "disc_o1", "disc_o2", "disc_o3", "disc_I11", "disc_I22", "disc_I33", "disc_I12",
              "disc_I23", "disc_I31"]
    unpack += [f"{n} = dp[{i}]" for i, n in enumerate(dnames)]
    src = [
        '"""GENERATED by ``python -m frisbee_gym.arm.derive`` from the Kane derivation. Do not edit."""',
        "",
        "from math import cos, sin, sqrt  # noqa: F401",
        "",
        "from numba import njit",
        "",
        f"TOR_NAMES = {tuple(TOR_NAMES)!r}",
        f"POINT_NAMES = {POINT_NAMES!r}",
    ]
    mf = [(f"M[{i}, {j}]", d["M"][i, j]) for i in range(6) for j in range(6)]
    mf += [(f"F[{i}]", d["F"][i]) for i in range(6)]
    src += _function("eval_mf", "q, u, tor, tau, dp, M, F", unpack + taus, mf)
    kin = []
    for k, p in enumerate(d["pos"]):
        kin += [(f"pos[{k}, {c}]", p[c]) for c in range(3)]
    kin += [(f"vdisc[{c}]", d["vdisc"][c]) for c in range(3)]
    kin += [(f"R[{i}, {j}]", d["R"][i, j]) for i in range(3) for j in range(3)]
    kin += [(f"w[{c}]", d["w_hand"][c]) for c in range(3)]
    src += _function("eval_kin", "q, u, tor, dp, pos, vdisc, R, w", unpack, kin)
    en = [("out[0]", d["ke"]), ("out[1]", d["pe"])]
    en += [(f"J[{i}, {j}]", d["J"][i, j]) for i in range(3) for j in range(6)]
    src += _function("eval_energy", "q, u, tor, dp, out, J", unpack, en)
    path.write_text("\n".join(src) + "\n")
    print(f"wrote {path} ({path.stat().st_size / 1e3:.0f} kB) in {time.perf_counter() - t0:.1f} s",
          file=sys.stderr)
    return path


if __name__ == "__main__":
    generate(Path(sys.argv[1]) if len(sys.argv) > 1 else OUT)
