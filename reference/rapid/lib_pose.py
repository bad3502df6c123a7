"""Pose and orientation math: Offs, PoseMult, PoseInv, PoseVect, OrientZYX, EulerZYX,
NOrient, RelTool, DefFrame, DefDFrame, Distance, DotProd, CrossProd, VectMagn and the operators
pos * pos (vector product), orient * orient (linking of rotations), -pos (DESIGN.md, "Library").

An orient is a unit quaternion [q1, q2, q3, q4] = [w, x, y, z] (q1 the scalar part), a pose
[[x, y, z], orient] maps a point p of the frame it describes to trans + rot p. Every function
computes in binary64 from its float32 inputs and rounds each component of its result to float32
once; angles are degrees.
"""
from __future__ import annotations

import math

from . import runtime as RT
from .calls import call
from .errors import run_error
from .registry import builtin

_f = RT.f32
_D2R = math.pi / 180.0
_R2D = 180.0 / math.pi


# ---------------------------------------------------------------- binary64 helpers
def qmul(a, b):
    aw, ax, ay, az = a
    bw, bx, by, bz = b
    return [aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw]


def qconj(q):
    return [q[0], -q[1], -q[2], -q[3]]


def qrot(q, v):
    """The vector v rotated by the unit quaternion q (q v q*)."""
    w, x, y, z = q
    vx, vy, vz = v
    # t = 2 (q_vec x v); v' = v + w t + q_vec x t
    tx = 2.0 * (y * vz - z * vy)
    ty = 2.0 * (z * vx - x * vz)
    tz = 2.0 * (x * vy - y * vx)
    return [vx + w * tx + (y * tz - z * ty),
            vy + w * ty + (z * tx - x * tz),
            vz + w * tz + (x * ty - y * tx)]


def cross(a, b):
    return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]


def dot(a, b):
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]


def pmul(p1, p2):
    """Pose product p1 p2 (frame 2 in frame 1, frame 1 in frame 0 -> frame 2 in frame 0)."""
    t = qrot(p1[1], p2[0])
    return [[p1[0][0] + t[0], p1[0][1] + t[1], p1[0][2] + t[2]], qmul(p1[1], p2[1])]


def pinv(p):
    qc = qconj(p[1])
    t = qrot(qc, p[0])
    return [[-t[0], -t[1], -t[2]], qc]


def q_axis(axis: int, deg: float):
    if not math.isfinite(deg):   # math.cos(inf) is a ValueError (a sensor value may be inf or NaN)
        raise run_error("ERR_ARGVALERR", f"rotation angle {deg} is not a finite number of degrees")
    h = deg * _D2R / 2.0
    q = [math.cos(h), 0.0, 0.0, 0.0]
    q[axis + 1] = math.sin(h)
    return q


def q_zyx(z, y, x):
    """Rotation by z about Z, then y about the new Y, then x about the new X (degrees)."""
    return qmul(qmul(q_axis(2, z), q_axis(1, y)), q_axis(0, x))


def matrix(q):
    w, x, y, z = q
    return [[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]]


def euler_zyx(q):
    """(z, y, x) degrees of the unit quaternion q, y in -90..90 (z, x in -180..180)."""
    r = matrix(q)
    y = math.atan2(-r[2][0], math.hypot(r[0][0], r[1][0]))
    if math.hypot(r[0][0], r[1][0]) < 1e-12:   # y = +-90: only z - x (or z + x) is defined
        z = math.atan2(-r[0][1], r[1][1])
        x = 0.0
    else:
        z = math.atan2(r[1][0], r[0][0])
        x = math.atan2(r[2][1], r[2][2])
    return z * _R2D, y * _R2D, x * _R2D


def frame_from_matrix(cols, origin):
    """Pose of the frame whose axes (unit, orthogonal, right-handed) are cols = [ex, ey, ez]."""
    ex, ey, ez = cols
    m = [[ex[0], ey[0], ez[0]], [ex[1], ey[1], ez[1]], [ex[2], ey[2], ez[2]]]
    tr = m[0][0] + m[1][1] + m[2][2]
    if tr > 0:
        s = math.sqrt(tr + 1.0) * 2
        q = [0.25 * s, (m[2][1] - m[1][2]) / s, (m[0][2] - m[2][0]) / s, (m[1][0] - m[0][1]) / s]
    elif m[0][0] > m[1][1] and m[0][0] > m[2][2]:
        s = math.sqrt(1.0 + m[0][0] - m[1][1] - m[2][2]) * 2
        q = [(m[2][1] - m[1][2]) / s, 0.25 * s, (m[0][1] + m[1][0]) / s, (m[0][2] + m[2][0]) / s]
    elif m[1][1] > m[2][2]:
        s = math.sqrt(1.0 + m[1][1] - m[0][0] - m[2][2]) * 2
        q = [(m[0][2] - m[2][0]) / s, (m[0][1] + m[1][0]) / s, 0.25 * s, (m[1][2] + m[2][1]) / s]
    else:
        s = math.sqrt(1.0 + m[2][2] - m[0][0] - m[1][1]) * 2
        q = [(m[1][0] - m[0][1]) / s, (m[0][2] + m[2][0]) / s, (m[1][2] + m[2][1]) / s, 0.25 * s]
    if q[0] < 0:
        q = [-c for c in q]
    return [list(origin), q]


# ---------------------------------------------------------------- float32 results
def r3(v):
    return [_f(v[0]), _f(v[1]), _f(v[2])]


def r4(q):
    return [_f(q[0]), _f(q[1]), _f(q[2]), _f(q[3])]


def rpose(p):
    return [r3(p[0]), r4(p[1])]


def b_posemult(p1, p2):
    return rpose(pmul(p1, p2))


def b_poseinv(p):
    return rpose(pinv(p))


def b_posevect(p, v):
    t = qrot(p[1], v)
    return r3([p[0][0] + t[0], p[0][1] + t[1], p[0][2] + t[2]])


def b_orientzyx(z, y, x):
    return r4(q_zyx(z, y, x))


def b_eulerzyx(ax, ay, az, rot):
    n = math.sqrt(sum(c * c for c in rot))
    if not n > 0 or not math.isfinite(n):
        raise run_error("ERR_ARGVALERR", "EulerZYX of an orientation that is not a rotation")
    z, y, x = euler_zyx([c / n for c in rot])
    if ax is not RT.ABSENT:
        return _f(x)
    if ay is not RT.ABSENT:
        return _f(y)
    return _f(z)


def b_norient(rot):
    n = math.sqrt(sum(c * c for c in rot))
    if not n > 0 or not math.isfinite(n):
        raise run_error("ERR_ARGVALERR", "NOrient of an orientation of length 0")
    return r4([c / n for c in rot])


def b_reltool(p, dx, dy, dz, rx, ry, rz):
    """Displaced in the tool's frame; rotations about x, then the new y, then the new z (ABB)."""
    q = p[1]
    t = qrot(q, [dx, dy, dz])
    rot = q
    for axis, a in ((0, rx), (1, ry), (2, rz)):
        if a is not RT.ABSENT:
            rot = qmul(rot, q_axis(axis, a))
    return [r3([p[0][0] + t[0], p[0][1] + t[1], p[0][2] + t[2]]), r4(rot), p[2][:], p[3][:]]


def sub(a, b):
    return [a[0] - b[0], a[1] - b[1], a[2] - b[2]]


def unit(v, what):
    n = math.sqrt(dot(v, v))
    if not n > 0 or not math.isfinite(n):
        raise run_error("ERR_ARGVALERR", what)
    return [v[0] / n, v[1] / n, v[2] / n]


def frame3(p1, p2, p3, origin=1):
    """Frame of three points: x from p1 toward p2, p3 on the positive-y side of the xy-plane;
    origin 1: p1, 2: p2, 3: the point of line p1-p2 nearest p3 (p3 on the y axis)."""
    ex = unit(sub(p2, p1), "DefFrame: the first two points coincide")
    ez = unit(cross(ex, sub(p3, p1)), "DefFrame: the three points are on one line")
    ey = cross(ez, ex)
    if origin == 1:
        o = p1
    elif origin == 2:
        o = p2
    elif origin == 3:
        s = dot(sub(p3, p1), ex)
        o = [p1[0] + s * ex[0], p1[1] + s * ex[1], p1[2] + s * ex[2]]
    else:
        raise run_error("ERR_ARGVALERR", f"DefFrame \\Origin {origin:g} is not 1, 2 or 3")
    return frame_from_matrix([ex, ey, ez], o)


def b_defframe(p1, p2, p3, origin):
    o = 1 if origin is RT.ABSENT else origin
    return rpose(frame3(p1[0], p2[0], p3[0], o))


def b_defdframe(o1, o2, o3, n1, n2, n3):
    """The displacement D with D old = new, from the frames of the three old and three new points."""
    fo = frame3(o1[0], o2[0], o3[0])
    fn = frame3(n1[0], n2[0], n3[0])
    return rpose(pmul(fn, pinv(fo)))


def b_distance(a, b):
    return _f(math.sqrt(dot(sub(a, b), sub(a, b))))


def b_dotprod(a, b):
    return _f(dot(a, b))


def b_crossprod(a, b):
    return r3(cross(a, b))


def b_vectmagn(v):
    return _f(math.sqrt(dot(v, v)))


def b_orientmult(a, b):
    return r4(qmul(a, b))


def b_posneg(v):
    return [-v[0], -v[1], -v[2]]


NS = {"_b_posemult": b_posemult, "_b_poseinv": b_poseinv, "_b_posevect": b_posevect,
      "_b_orientzyx": b_orientzyx, "_b_eulerzyx": b_eulerzyx, "_b_norient": b_norient,
      "_b_reltool": b_reltool, "_b_defframe": b_defframe, "_b_defdframe": b_defdframe,
      "_b_distance": b_distance, "_b_dotprod": b_dotprod, "_b_crossprod": b_crossprod,
      "_b_vectmagn": b_vectmagn, "_b_orientmult": b_orientmult, "_b_posneg": b_posneg}


# ---------------------------------------------------------------- declarations
def _function(name, params, returns, pyname, *names, errors=()):
    """A pose function: computed at load time when its arguments are constants."""
    builtin(name, "function", params, returns=returns, code=call(pyname, *names, fold=True), errors=errors)


_ANGLE = ("ERR_ARGVALERR",)   # a rotation angle that is not a finite number, points on one line
_function("PoseMult", "pose Pose1, pose Pose2", "pose", "_b_posemult", "pose1", "pose2")
_function("PoseInv", "pose Pose", "pose", "_b_poseinv", "pose")
_function("PoseVect", "pose Pose, pos Pos", "pos", "_b_posevect", "pose", "pos")
_function("OrientZYX", "num ZAngle, num YAngle, num XAngle", "orient", "_b_orientzyx", "zangle", "yangle", "xangle",
          errors=_ANGLE)
_function("EulerZYX", "\\switch X | \\switch Y | \\switch Z, orient Rotation", "num", "_b_eulerzyx",
          "x", "y", "z", "rotation", errors=_ANGLE)
_function("NOrient", "orient Rotation", "orient", "_b_norient", "rotation", errors=_ANGLE)
_function("RelTool", "robtarget Point, num Dx, num Dy, num Dz, \\num Rx, \\num Ry, \\num Rz", "robtarget",
          "_b_reltool", "point", "dx", "dy", "dz", "rx", "ry", "rz", errors=_ANGLE)
_function("DefFrame", "robtarget NewP1, robtarget NewP2, robtarget NewP3, \\num Origin", "pose", "_b_defframe",
          "newp1", "newp2", "newp3", "origin", errors=_ANGLE)
_function("DefDFrame", "robtarget OldP1, robtarget OldP2, robtarget OldP3, robtarget NewP1, robtarget NewP2, "
          "robtarget NewP3", "pose", "_b_defdframe", "oldp1", "oldp2", "oldp3", "newp1", "newp2", "newp3",
          errors=_ANGLE)
_function("Distance", "pos Point1, pos Point2", "num", "_b_distance", "point1", "point2")
_function("DotProd", "pos Vector1, pos Vector2", "num", "_b_dotprod", "vector1", "vector2")
_function("CrossProd", "pos Vector1, pos Vector2", "pos", "_b_crossprod", "vector1", "vector2")
_function("VectMagn", "pos Vector", "num", "_b_vectmagn", "vector")
builtin("Offs", "function", "robtarget Point, num XOffset, num YOffset, num ZOffset", returns="robtarget",
        code=call("_b_offs", "point", "xoffset", "yoffset", "zoffset"))


def binary_op(op, ta, tb, a_code, b_code):
    """Python code of ``a op b`` for the pos / orient operators this module adds, else None."""
    if op == "*" and ta == tb == "pos":
        return f"_b_crossprod({a_code}, {b_code})", "pos"
    if op == "*" and ta == tb == "orient":
        return f"_b_orientmult({a_code}, {b_code})", "orient"
    return None
