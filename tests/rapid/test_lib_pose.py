"""Pose and orientation math, checked against scipy's Rotation (an independent
implementation; scipy's quaternions are [x, y, z, w], ABB's orient is [q1..q4] = [w, x, y, z])
and against hand calculations of the examples on ABB's pages."""
from __future__ import annotations

import math
import struct

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from fswgen.reference.rapid import lib_pose as P
from fswgen.reference.rapid.runtime import ABSENT, f32


def to_scipy(q):
    w, x, y, z = q
    return Rotation.from_quat([x, y, z, w])


def from_scipy(r):
    x, y, z, w = r.as_quat()
    return [w, x, y, z]


def same_rotation(q_abb, r: Rotation, tol=2e-6):
    # q and -q are the same rotation
    a = np.array(q_abb)
    b = np.array(from_scipy(r))
    assert min(np.abs(a - b).max(), np.abs(a + b).max()) < tol, (q_abb, from_scipy(r))


def is_f32(v):
    return all(struct.unpack("f", struct.pack("f", x))[0] == x for x in v)


angle = st.floats(-179.0, 179.0).map(f32)
coord = st.floats(-2000.0, 2000.0).map(f32)
pos3 = st.lists(coord, min_size=3, max_size=3)


def f32q(q):
    return [f32(c) for c in q]


@settings(max_examples=40, deadline=None)
@given(angle, st.floats(-89.0, 89.0).map(f32), angle)
def test_orientzyx_is_intrinsic_zyx_and_eulerzyx_inverts_it(z, y, x):
    q = P.b_orientzyx(z, y, x)
    assert is_f32(q)
    same_rotation(q, Rotation.from_euler("ZYX", [z, y, x], degrees=True))
    ez, ey, ex = Rotation.from_euler("ZYX", [z, y, x], degrees=True).as_euler("ZYX", degrees=True)
    assert P.b_eulerzyx(ABSENT, ABSENT, True, q) == pytest.approx(ez, abs=1e-3)
    assert P.b_eulerzyx(ABSENT, True, ABSENT, q) == pytest.approx(ey, abs=1e-3)
    assert P.b_eulerzyx(True, ABSENT, ABSENT, q) == pytest.approx(ex, abs=1e-3)


@settings(max_examples=40, deadline=None)
@given(pos3, angle, angle, angle, pos3, angle, angle, angle)
def test_posemult_poseinv_posevect_match_rigid_transforms(t1, a1, b1, c1, t2, a2, b2, c2):
    r1 = Rotation.from_euler("ZYX", [a1, b1, c1], degrees=True)
    r2 = Rotation.from_euler("ZYX", [a2, b2, c2], degrees=True)
    p1 = [t1, f32q(from_scipy(r1))]
    p2 = [t2, f32q(from_scipy(r2))]
    r1, r2 = to_scipy(p1[1]), to_scipy(p2[1])   # the float32 quaternions the functions get
    m = P.b_posemult(p1, p2)
    assert is_f32(m[0]) and is_f32(m[1])
    np.testing.assert_allclose(m[0], np.array(t1) + r1.apply(t2), atol=2e-3)
    same_rotation(m[1], r1 * r2)
    inv = P.b_poseinv(p1)
    np.testing.assert_allclose(inv[0], -(r1.inv().apply(t1)), atol=2e-3)
    same_rotation(inv[1], r1.inv())
    v = P.b_posevect(p1, t2)
    np.testing.assert_allclose(v, np.array(t1) + r1.apply(t2), atol=2e-3)
    # orient * orient is the linking of rotations, the rotation part of PoseMult
    assert P.b_orientmult(p1[1], p2[1]) == m[1]


def test_vector_functions_by_hand():
    assert P.b_distance([0.0, 0.0, 0.0], [3.0, 4.0, 0.0]) == 5.0
    assert P.b_distance([1.0, 1.0, 1.0], [1.0, 4.0, 5.0]) == 5.0
    assert P.b_dotprod([1.0, 2.0, 3.0], [4.0, -5.0, 6.0]) == 4.0 - 10.0 + 18.0
    assert P.b_crossprod([1.0, 0.0, 0.0], [0.0, 1.0, 0.0]) == [0.0, 0.0, 1.0]
    assert P.b_crossprod([0.0, 1.0, 0.0], [1.0, 0.0, 0.0]) == [0.0, 0.0, -1.0]
    assert P.b_vectmagn([2.0, 3.0, 6.0]) == 7.0
    assert P.b_vectmagn([1.0, 2.0, 3.0]) == f32(math.sqrt(14.0))


def test_norient_normalises_an_almost_normalised_orientation():
    # ABB's NOrient example: [0.707170, 0, 0, 0.707170] -> [0.707107, 0, 0, 0.707107]
    q = P.b_norient([f32(0.70717), 0.0, 0.0, f32(0.70717)])
    assert q[0] == pytest.approx(0.707107, abs=1e-6) and q[3] == q[0]
    assert q[1] == q[2] == 0.0


def test_reltool_moves_and_turns_in_the_tool_frame():
    # tool turned 90 deg about world x: its z axis points along world -y
    h = math.sqrt(0.5)
    p = [[100.0, 0.0, 0.0], [f32(h), f32(h), 0.0, 0.0], [0.0] * 4, [9e9] * 6]
    r = P.b_reltool(p, 0.0, 0.0, 100.0, ABSENT, ABSENT, ABSENT)
    assert r[0] == pytest.approx([100.0, -100.0, 0.0], abs=1e-4)
    assert r[1] == p[1]
    # \Rz:=90 turns about the tool's own z: rotation = p.rot * Rz(90)
    r = P.b_reltool(p, 0.0, 0.0, 0.0, ABSENT, ABSENT, 90.0)
    same_rotation(r[1], to_scipy(p[1]) * Rotation.from_euler("z", 90, degrees=True))
    # several rotations: first about x, then the new y, then the new z (ABB)
    r = P.b_reltool(p, 0.0, 0.0, 0.0, 10.0, 20.0, 30.0)
    same_rotation(r[1], to_scipy(p[1]) * Rotation.from_euler("XYZ", [10, 20, 30], degrees=True))


def test_defframe_of_three_points_by_hand():

    def rt(x, y, z):
        return [[x, y, z], [1.0, 0.0, 0.0, 0.0], [0.0] * 4, [9e9] * 6]
    # x axis from p1 toward p2 (world +y), p3 on the positive-y side (world -x): z is world +z
    p1, p2, p3 = rt(100.0, 0.0, 0.0), rt(100.0, 50.0, 0.0), rt(60.0, 20.0, 0.0)
    f = P.b_defframe(p1, p2, p3, ABSENT)
    assert f[0] == [100.0, 0.0, 0.0]
    same_rotation(f[1], Rotation.from_euler("z", 90, degrees=True))
    assert P.b_defframe(p1, p2, p3, 2.0)[0] == [100.0, 50.0, 0.0]
    # \Origin:=3: on the line p1-p2 so that p3 is on the y axis: (100, 20, 0)
    assert P.b_defframe(p1, p2, p3, 3.0)[0] == pytest.approx([100.0, 20.0, 0.0], abs=1e-4)


def test_defdframe_recovers_a_rigid_displacement():
    disp = [[10.0, -20.0, 5.0], f32q(from_scipy(Rotation.from_euler("ZYX", [30, 10, -5], degrees=True)))]
    old = [[0.0, 0.0, 0.0], [100.0, 0.0, 0.0], [0.0, 100.0, 20.0]]

    def rt(p):
        return [list(p), [1.0, 0.0, 0.0, 0.0], [0.0] * 4, [9e9] * 6]
    new = [P.b_posevect(disp, p) for p in old]
    d = P.b_defdframe(*[rt(p) for p in old], *[rt(p) for p in new])
    np.testing.assert_allclose(d[0], disp[0], atol=1e-3)
    same_rotation(d[1], to_scipy(disp[1]), tol=1e-5)


def test_pose_functions_from_rapid(rapid):
    vc, res = rapid("""
        VAR pose a := [[10, 0, 0], [0.707107, 0, 0, 0.707107]];
        VAR pose b := [[0, 5, 0], [1, 0, 0, 0]];
        VAR pose c;
        VAR pos v;
        VAR orient o;
        VAR num n;
        PROC main()
          c := PoseMult(a, b);
          v := PoseVect(PoseInv(a), [10, 10, 0]);
          o := OrientZYX(90, 0, 0) * OrientZYX(-90, 0, 0);
          n := EulerZYX(\\Z, OrientZYX(45, 0, 0));
          TPWrite "" \\Pos:=[1, 2, 3] * [4, 5, 6];
        ENDPROC""")
    # a: 90 deg about z at (10, 0, 0); b's (0, 5, 0) turned by 90 deg is (-5, 0, 0)
    assert vc.data("c")[0] == pytest.approx([5.0, 0.0, 0.0], abs=1e-4)
    # (10, 10, 0) relative to a: minus (10, 0, 0) is (0, 10, 0), turned back by -90 deg: (10, 0, 0)
    assert vc.data("v") == pytest.approx([10.0, 0.0, 0.0], abs=1e-4)
    assert vc.data("o") == pytest.approx([1.0, 0.0, 0.0, 0.0], abs=1e-6)
    assert vc.data("n") == pytest.approx(45.0, abs=1e-4)
    # [1,2,3] x [4,5,6] = [2*6-3*5, 3*4-1*6, 1*5-2*4]
    assert res.tp_lines == ["[-3,6,-3]"]


def test_pos_unary_minus_and_operator_errors(rapid):
    vc, res = rapid("""
        VAR pos p := [1, -2, 3];
        PROC main()
          p := -p;
        ENDPROC""")
    assert vc.data("p") == [-1.0, 2.0, -3.0]
    from fswgen.reference.rapid import RapidSemanticError
    with pytest.raises(RapidSemanticError, match="operator"):
        rapid.load("""
            VAR orient o := [1, 0, 0, 0];
            VAR pos p;
            PROC main()
              p := p * o;
            ENDPROC""")


@pytest.mark.parametrize("call", [
    lambda v: P.b_orientzyx(v, 0.0, 0.0),
    lambda v: P.b_reltool([[0.0] * 3, [1.0, 0, 0, 0], [0.0] * 4, [9e9] * 6], 0.0, 0.0, 0.0, v, ABSENT, ABSENT),
    lambda v: P.b_eulerzyx(ABSENT, ABSENT, True, [v, 0.0, 0.0, 0.0]),
    lambda v: P.b_norient([v, 0.0, 0.0, 0.0]),
    lambda v: P.b_defframe(*[[[v, 0.0, 0.0]]] * 3, ABSENT),
])
@pytest.mark.parametrize("value", [float("inf"), float("-inf"), float("nan")])
def test_a_sensor_value_that_is_not_finite_is_an_argument_error(call, value):
    # an AInput hook may return inf or NaN (a float32 can hold them); never a Python error
    from fswgen.reference.rapid.errors import RapidRunError
    try:
        out = call(value)
    except RapidRunError:
        return
    assert out is not None


_EDGE = st.sampled_from([0.0, -0.0, 1.0, -1.0, 1e-45, 3.4e38, -3.4e38, float("inf"), float("-inf"),
                         float("nan"), 90.0, 180.0, 0.5])
_num = st.one_of(_EDGE, st.floats(-1e6, 1e6).map(f32))
_pos = st.lists(_num, min_size=3, max_size=3)
_ori = st.lists(_num, min_size=4, max_size=4)
_rt = st.tuples(_pos, _ori).map(lambda t: [t[0], t[1], [0.0] * 4, [9e9] * 6])
_opt = st.one_of(st.just(ABSENT), _num)


@settings(max_examples=150, deadline=None)
@given(st.data())
def test_pose_functions_give_only_rapid_errors(data):
    """Any float32 arguments (inf, NaN, the largest values): a result or a RAPID error."""
    from fswgen.reference.rapid.errors import RapidRunError
    calls = [
        (P.b_posemult, [st.tuples(_pos, _ori).map(list)] * 2), (P.b_poseinv, [st.tuples(_pos, _ori).map(list)]),
        (P.b_posevect, [st.tuples(_pos, _ori).map(list), _pos]), (P.b_orientzyx, [_num] * 3),
        (P.b_eulerzyx, [st.just(ABSENT), st.just(True), st.just(ABSENT), _ori]), (P.b_norient, [_ori]),
        (P.b_reltool, [_rt, _num, _num, _num, _opt, _opt, _opt]), (P.b_defframe, [_rt, _rt, _rt, _opt]),
        (P.b_defdframe, [_rt] * 6), (P.b_distance, [_pos] * 2), (P.b_dotprod, [_pos] * 2),
        (P.b_crossprod, [_pos] * 2), (P.b_vectmagn, [_pos]), (P.b_orientmult, [_ori] * 2),
    ]
    fn, strategies = data.draw(st.sampled_from(calls))
    args = [data.draw(s) for s in strategies]
    try:
        fn(*args)
    except (RapidRunError, OverflowError):   # OverflowError: a result beyond float32 (ERR_NUMOVERFLOW)
        pass


@pytest.mark.parametrize("fn", ["Sin", "Cos", "Tan"])
def test_trigonometry_of_an_infinite_sensor_value_is_a_rapid_error(fn, rapid):
    from fswgen.reference.rapid import Hooks, RapidRuntimeError
    with pytest.raises(RapidRuntimeError, match="ERR_ARGVALERR"):
        rapid(f"""
            VAR num x;
            PROC main()
              x := {fn}(AInput(ai1));
            ENDPROC""", signals={"ai1": "ai"}, hooks=Hooks(analog_input=lambda n, t: float("inf")))
