"""Tests for fswgen.reference.tracking_controller: the per-sample step of the SPC tracking controller.

Expected values come from outside the code under test:

* a second, independent float32 implementation of one step, written with
  numpy.float32 scalar arithmetic in the order documented in the module
  docstring of reference/tracking_controller.py (bit-for-bit comparison);
* eqs. 26 and 27 re-evaluated from the logged signals;
* closed forms derived below for the loop with a perfect model.

Derivation used by the closed-loop tests (plant hypothesis "filtered", no
noise, Kalman filter started at its steady state so that the filtered force
f(k) equals the plant's model output m(k) exactly):

  Delay-free model output y(k) = (b/a) u, delayed output m(k) = y(k - nd).
  With a perfect model the predictor-corrector gives e1 = y - m, so the
  corrected error is e = r - f - e1 = r - y (- D for a force offset D).
  The law v b U = v a R - g E with a Y = b U gives

      (v a - g) (Y - R) = g D,

  so with zero initial error Y(k) = r(k) for all k (the law uses r(k+1) to
  make u(k), which reaches y at k+1): the delay-free output follows r with
  NO lag and the filtered force is f(k) = r(k - nd): exactly nd samples of
  lag, not nd + 1, and the designed poles do not appear in r -> f at all.
  They shape the disturbance response instead:

      f - r = D + z^-nd g(z) / (v(z) a(z) - g(z)) D,

  which tends to 0 (g(1) / (v(1) a(1) - g(1)) = -1: integral action) with the
  slowest desired pole exp(-T / 0.9 s) = 0.8948.
  With preview p the controller sees r(k + p): f(k) = r(k + p - nd).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from fswgen.reference.f32 import f32_down, f32_up
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from scipy.signal import lfilter

from fswgen.reference.tracking_controller import Controller, ControllerParams
from fswgen.reference.design import PAPER_GAIN_SPEC, PoleSpec, design, gains_for_poles
from fswgen.reference.model import DynamicModel, StaticModel
from fswgen.reference.plant import Plant, PlantConfig
from fswgen.reference.reference_signals import Constant, Sinusoid, Steps, Table
from fswgen.reference.simulate import closed_loop

# ---------------------------------------------------------------- the paper's numbers, by hand
T = 0.1
ND = 5
A1, A2, B1, B2 = -0.8476, 0.0477, 0.0122, 0.0  # eq. 16
C_STATIC, ALPHA, BETA, GAMMA = 6.18e-2, 0.185, -0.374, 2.650  # eqs. 6-7
V_MM_S, W_KRPM = 2.18, 1.81  # Fig. 7 / Fig. 9 operating point
PF = V_MM_S**ALPHA * W_KRPM**BETA  # v^alpha w^beta
KB1, KB2 = PF * B1, PF * B2
DC = (B1 + B2) / (1.0 + A1 + A2)  # b(1)/a(1)
R_KN2 = 0.0152
Q_RATIO = 0.05
# Steady state of the random-walk Kalman filter with Q = 0.05 R: K^2/(1-K) = 0.05 -> K = 0.2,
# prior P- = K R / (1 - K) = 0.25 R, posterior P = (1 - K) P- = 0.2 R.
P_STEADY = 0.2 * R_KN2
D0 = 4.5
M0 = DC * PF * D0**GAMMA  # steady-state force at D0 (3.036 kN)
SLOWEST_POLE = math.exp(-T / 0.9)  # PAPER_GAIN_SPEC tau = 0.9 s

MODEL = DynamicModel(A1, A2, B1, B2, ND, T)
STATIC = StaticModel(C_STATIC, ALPHA, BETA, GAMMA)
GAINS = design(MODEL, PAPER_GAIN_SPEC.poles(T)).gains
G1, G2, G3 = GAINS.g1, GAINS.g2, GAINS.g3
# eq. 23: v a - g, highest power first
CHAR = np.array([1.0, A1 - 1.0 - G1, A2 - A1 - G2, -A2 - G3])

# A Table 2 model with b2 != 0 (run 3; zero -b2/b1 = -0.78 inside the unit circle), so that the
# b2 terms of eqs. 26-27 are exercised too (eq. 16 has b2 = 0).
RUN3 = DynamicModel(-1.05, 0.237, 6.73e-3, 5.24e-3, ND, T)
MODELS = {"eq16": MODEL, "run3": RUN3}

F32 = np.float32
ULP32_AT_4P8 = float(np.spacing(F32(4.8)))  # 4.77e-7 mm


def make_params(model: DynamicModel = MODEL, **overrides) -> ControllerParams:
    if model is not MODEL:
        g = design(model, PAPER_GAIN_SPEC.poles(T)).gains
        overrides = {"a1": model.a1, "a2": model.a2, "b1": model.b1, "b2": model.b2,
                     "g1": g.g1, "g2": g.g2, "g3": g.g3, **overrides}
    base = dict(
        T_s=T, nd=ND, a1=A1, a2=A2, b1=B1, b2=B2, process_factor=PF,
        g1=G1, g2=G2, g3=G3, gamma=GAMMA,
        depth_min_mm=4.17, depth_max_mm=4.8, depth_rate_mm_s=0.5,
        kalman_R_kN2=R_KN2, kalman_Q_kN2=Q_RATIO * R_KN2,
        initial_depth_mm=D0,
        # guards off: these tests are about the control law (tests/verification/test_guards.py has the guards)
        sensor_min_kN=-1e9, sensor_max_kN=1e9, force_abort_kN=1e9, frozen_samples=10**9,
    )
    base.update(overrides)
    return ControllerParams(**base)


def make_plant(model: DynamicModel = MODEL, seed: int = 0, **config) -> Plant:
    config.setdefault("hypothesis", "filtered")
    config.setdefault("filter_q_ratio", Q_RATIO)
    return Plant(model, STATIC, V_MM_S, W_KRPM, PlantConfig(**config), seed=seed)


def run_open(ctrl: Controller, forces) -> list:
    ctrl.start()
    return [ctrl.step(float(f), k) for k, f in enumerate(forces)]


def col(samples, name) -> np.ndarray:
    return np.array([getattr(s, name) for s in samples], dtype=float)


def perfect_loop(reference, samples, model=MODEL, **param_overrides):
    """Closed loop on the noise-free "filtered" plant with the Kalman filter at steady state."""
    param_overrides.setdefault("kalman_P0_kN2", P_STEADY)
    plant_kw = param_overrides.pop("plant", {})
    ctrl = Controller(make_params(model, **param_overrides), reference)
    return closed_loop(ctrl, make_plant(model, **plant_kw), samples)


# ================================================================ float32: an independent step
class Float32Step:
    """One controller step with numpy.float32 scalars only, in the documented order.

    Constants are float64 expressions rounded once (as the robot reads a RAPID
    literal). Pow follows the project's documented model of RAPID Pow
    (float64 power of the float32 arguments, rounded once); every other
    operation is a float32 operation of numpy.
    """

    def __init__(self, p: ControllerParams, reference):
        self.p, self.ref = p, reference
        phi = math.exp(-p.kalman_lambda_per_s * p.T_s)
        self.T, self.PHI, self.PHI2 = F32(p.T_s), F32(phi), F32(phi * phi)
        self.Q, self.R = F32(p.kalman_Q_kN2), F32(p.kalman_R_kN2)
        self.P0 = F32(p.kalman_R_kN2 if p.kalman_P0_kN2 is None else p.kalman_P0_kN2)
        self.A1, self.A2 = F32(p.a1), F32(p.a2)
        self.AM1, self.A2MA1 = F32(p.a1 - 1.0), F32(p.a2 - p.a1)
        kb1, kb2 = p.process_factor * p.b1, p.process_factor * p.b2
        self.KB1, self.KB2, self.KB1MKB2 = F32(kb1), F32(kb2), F32(kb1 - kb2)
        self.G1, self.G2, self.G3 = F32(p.g1), F32(p.g2), F32(p.g3)
        self.GAMMA, self.INV_GAMMA = F32(p.gamma), F32(1.0 / p.gamma)
        self.DMIN, self.DMAX = F32(p.depth_min_mm), F32(p.depth_max_mm)
        self.DD = F32(p.depth_rate_mm_s * p.T_s)
        self.D0 = F32(p.initial_depth_mm)
        self.SCALE, self.OFFSET = F32(p.force_scale_kN_per_V), F32(p.force_offset_kN)
        self.ONE, self.ZERO = F32(1.0), F32(0.0)
        u0 = self.pow(self.D0, self.GAMMA)
        self.u = [u0] * (p.nd + 2)  # u[i] = u(k-1-i)
        self.e1 = [self.ZERO, self.ZERO]  # e1(k-1), e1(k-2)
        self.e = [self.ZERO, self.ZERO]
        self.d_prev = self.D0
        self.f_hat = self.P = self.ZERO

    @staticmethod
    def pow(x, y):
        return F32(math.pow(float(x), float(y)))

    def r(self, k):
        v = self.ref.value_f32(k)
        x = F32(v)
        assert float(x) == v, "value_f32 must return float32 values"
        return x

    def step(self, ai, k):
        nd, pv = self.p.nd, self.p.preview_samples
        y = self.SCALE * F32(ai) + self.OFFSET
        if k == 0:
            self.f_hat, self.P = y, self.P0
        f_pred = self.PHI * self.f_hat
        p_pred = self.PHI2 * self.P + self.Q
        kg = p_pred / (p_pred + self.R)
        self.f_hat = f_pred + kg * (y - f_pred)
        self.P = (self.ONE - kg) * p_pred
        f = self.f_hat
        # reference values straight from the signal (k < 0 reads as k = 0)
        r_next, r0, r1, r2 = self.r(k + 1 + pv), self.r(k + pv), self.r(k + pv - 1), self.r(k + pv - 2)
        u = self.u
        e1 = (((-self.A1 * self.e1[0] - self.A2 * self.e1[1]) + self.KB1 * (u[0] - u[nd]))
              + self.KB2 * (u[1] - u[nd + 1]))
        e = (r0 - f) - e1
        ff = ((r_next + self.AM1 * r0) + self.A2MA1 * r1) - self.A2 * r2
        fb = (self.G1 * e + self.G2 * self.e[0]) + self.G3 * self.e[1]
        uk = (((self.KB1MKB2 * u[0] + self.KB2 * u[1]) + ff) - fb) / self.KB1
        d = self.pow(uk, self.INV_GAMMA) if uk > self.ZERO else self.DMIN
        d_free = d
        d = min(max(d, self.DMIN), self.DMAX)
        dd = d - self.d_prev
        if dd > self.DD:
            d = self.d_prev + self.DD
        elif dd < -self.DD:
            d = self.d_prev - self.DD
        limited = 0
        if d != d_free or uk <= self.ZERO:
            limited = 1
            uk = self.pow(d, self.GAMMA)
        self.u = [uk] + u[:-1]
        self.e1 = [e1, self.e1[0]]
        self.e = [e, self.e[0]]
        self.d_prev = d
        r_now = r0 if pv == 0 else self.r(k)
        out = (F32(k) * self.T, y, f, r_now, e1, e, uk, d)
        for x in out:
            assert type(x) is F32, type(x)
        return out, limited


FLOAT_FIELDS = ("t_s", "F_raw_kN", "F_hat_kN", "r_kN", "e1_kN", "e_kN", "u", "d_cmd_mm")


def random_force(seed, n=200, mean=3.7, std=0.1):
    return mean + std * np.random.default_rng(seed).standard_normal(n)


@pytest.mark.parametrize("model", ["eq16", "run3"])
@pytest.mark.parametrize("preview", [0, ND])
@pytest.mark.parametrize(
    "reference", [Constant(3.7), Sinusoid(3.7, 0.3, 0.2)], ids=["constant", "sinusoid"]
)
def test_float32_mode_matches_independent_float32_step_bit_for_bit(reference, preview, model):
    params = make_params(MODELS[model], preview_samples=preview)
    ctrl = Controller(params, reference, precision="float32")
    mine = Float32Step(params, reference)
    forces = random_force(1234)
    limited = []
    for k, ai in enumerate(forces):
        s = ctrl.step(float(ai), k)
        expected, lim = mine.step(ai, k)
        assert s.k == k
        assert s.limited == lim, k
        limited.append(lim)
        for name, want in zip(FLOAT_FIELDS, expected):
            got = getattr(s, name)
            assert float(F32(got)) == got, f"{name} at k={k} is not a float32 value"
            assert F32(got).view(np.uint32) == want.view(np.uint32), f"{name} at k={k}: {got!r} != {want!r}"
    # the comparison covered both branches of the limiter
    assert 0 < sum(limited) < len(limited)


def test_float32_and_float64_agree_to_float32_accuracy_but_are_not_identical():
    """Tolerance: one step rounds ~10 operations on terms up to ~7 kN (half ulp 2.4e-7 kN),
    i.e. <= 2.4e-6 kN in the numerator of eq. 27; dividing by KB1 = 0.0113 gives 2.1e-4 in u,
    and d = u^(1/gamma) turns it into d/(gamma u) * 2.1e-4 = 6.6e-6 mm, about 14 float32 ulps
    at 4.5 mm per step. The controller's internal loop forgets errors with its slowest pole
    (0.895, sum of 0.895^k ~ 10), so errors stay below ~140 ulps; allow 300 ulps (1.4e-4 mm).
    """
    n_identical = 0
    worst_ulps = 0.0
    for seed in range(3):
        for reference in (Constant(3.7), Sinusoid(3.7, 0.3, 0.2)):
            forces = random_force(seed)
            s64 = run_open(Controller(make_params(), reference, "float64"), forces)
            s32 = run_open(Controller(make_params(), reference, "float32"), forces)
            d64, d32 = col(s64, "d_cmd_mm"), col(s32, "d_cmd_mm")
            ulps = np.abs(d64 - d32) / ULP32_AT_4P8
            worst_ulps = max(worst_ulps, float(ulps.max()))
            n_identical += int(np.sum(d64 == d32))
            # the filtered force: float32 of a 3.7 kN signal, well below 1e-5 relative
            np.testing.assert_allclose(col(s32, "F_hat_kN"), col(s64, "F_hat_kN"), rtol=1e-5)
    assert worst_ulps <= 300
    # float32 really rounds: nearly all depths differ from float64 (equal only on
    # limit values like 4.8 where both clamp, and by coincidence)
    assert n_identical < 0.1 * 6 * 200
    assert worst_ulps > 1


# ================================================================ safety properties
@st.composite
def scenarios(draw):
    tau = draw(st.floats(0.05, 3.0))
    wn = draw(st.floats(1.0, 60.0))
    zeta = draw(st.floats(0.3, 2.0))
    poles = PoleSpec(tau, wn, zeta).poles(T)
    gains = gains_for_poles(MODEL, poles)  # design() refuses repeated poles, see the report
    d_min = draw(st.floats(4.17, 4.78))
    d_max = draw(st.floats(d_min + 0.01, 4.8))
    rate = draw(st.floats(0.0, 0.5, exclude_min=True).filter(lambda x: x >= 1e-4))
    d0 = draw(st.floats(d_min, d_max))
    level = draw(st.floats(2.0, 5.0))
    sine = draw(st.booleans())
    reference = Sinusoid(level, 0.5, 0.2) if sine else Constant(level)
    n = draw(st.integers(20, 120))
    wild = draw(st.booleans())
    if wild:
        forces = draw(st.lists(st.floats(0.0, 20.0), min_size=n, max_size=n))
    else:
        base = draw(st.floats(2.0, 5.0))
        noise = draw(st.lists(st.floats(-0.3, 0.3), min_size=n, max_size=n))
        forces = [base + x for x in noise]
    params = make_params(
        g1=gains.g1, g2=gains.g2, g3=gains.g3,
        depth_min_mm=d_min, depth_max_mm=d_max, depth_rate_mm_s=rate, initial_depth_mm=d0,
    )
    return params, reference, forces


def raw_u_from_log(u, e, params: ControllerParams, reference, precision="float64"):
    """u(k) of eq. 27 before the limiter, from the logged (post-anti-windup) history.

    Returns (u_raw, scale) where scale is the sum of the absolute terms / KB1,
    for judging how close to zero u_raw is.
    """
    kb1 = params.process_factor * params.b1
    kb2 = params.process_factor * params.b2
    ref = reference.value_f32 if precision == "float32" else reference.value_kN
    pv = params.preview_samples
    u0 = params.initial_depth_mm**params.gamma
    out, scale = [], []
    for k in range(len(u)):
        u1 = u[k - 1] if k >= 1 else u0
        u2 = u[k - 2] if k >= 2 else u0
        e_1 = e[k - 1] if k >= 1 else 0.0
        e_2 = e[k - 2] if k >= 2 else 0.0
        rr = [ref(k + pv + 1), ref(k + pv), ref(k + pv - 1), ref(k + pv - 2)]
        terms = [
            (kb1 - kb2) * u1, kb2 * u2,
            rr[0], (params.a1 - 1.0) * rr[1], (params.a2 - params.a1) * rr[2], -params.a2 * rr[3],
            -params.g1 * e[k], -params.g2 * e_1, -params.g3 * e_2,
        ]
        out.append(sum(terms) / kb1)
        scale.append(sum(abs(t) for t in terms) / kb1)
    return np.array(out), np.array(scale)


@pytest.mark.slow  # a property test (hypothesis): python -m pytest -m 'not slow' leaves it out
@pytest.mark.parametrize("precision", ["float64", "float32"])
@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(scenario=scenarios())
def test_depth_within_limits_and_rate_and_anti_windup(precision, scenario):
    params, reference, forces = scenario
    ctrl = Controller(params, reference, precision)
    samples = run_open(ctrl, forces)
    d = col(samples, "d_cmd_mm")
    u = col(samples, "u")
    limited = col(samples, "limited")
    if precision == "float32":
        q = lambda x: float(F32(x))  # noqa: E731
        # the limits become float32 literals rounded inward (a limit the robot rounds outward could be crossed):
        # within one ulp, never outside
        lo, hi = f32_up(params.depth_min_mm), f32_down(params.depth_max_mm)
        d_start = q(params.initial_depth_mm)
        assert params.depth_min_mm <= lo <= params.depth_min_mm + ULP32_AT_4P8
        assert params.depth_max_mm - ULP32_AT_4P8 <= hi <= params.depth_max_mm
        rate_tol = 2 * ULP32_AT_4P8
    else:
        lo, hi, d_start = params.depth_min_mm, params.depth_max_mm, params.initial_depth_mm
        rate_tol = 1e-12
    assert np.all(np.isfinite(d)) and np.all(np.isfinite(u))
    assert np.all(d >= lo) and np.all(d <= hi)
    steps = np.diff(np.concatenate([[d_start], d]))
    assert np.all(np.abs(steps) <= params.depth_rate_mm_s * T + rate_tol)

    # anti-windup: the logged u is the applied depth's u on limited samples,
    # and the depth is u^(1/gamma) on the others
    for k in range(len(samples)):
        if precision == "float64":
            if limited[k]:
                assert u[k] == math.pow(d[k], params.gamma)
            else:
                assert d[k] == math.pow(u[k], 1.0 / params.gamma)
        else:
            if limited[k]:
                assert u[k] == float(F32(math.pow(d[k], float(F32(params.gamma)))))
            else:
                assert d[k] == pytest.approx(u[k] ** (1.0 / params.gamma), rel=3e-7)

    # u <= 0 (re-evaluated from the log with eq. 27) never increases the depth; and
    # the limiter acts exactly when the unconstrained depth breaks a limit
    u_raw, scale = raw_u_from_log(u, col(samples, "e_kN"), params, reference, precision)
    margin = (1e-9 if precision == "float64" else 1e-5) * scale
    prev = np.concatenate([[d_start], d[:-1]])
    dd_max = params.depth_rate_mm_s * T
    for k in range(len(samples)):
        if u_raw[k] < -margin[k]:
            assert d[k] <= prev[k]
            assert limited[k] == 1
        elif u_raw[k] > margin[k]:
            d_free = u_raw[k] ** (1.0 / params.gamma)
            rel = margin[k] / u_raw[k] + 1e-6  # d_free's relative uncertainty, with slack
            tol = rel * d_free
            clamped = min(max(d_free, lo), hi)
            outside = d_free > hi + tol or d_free < lo - tol or abs(clamped - prev[k]) > dd_max + tol
            inside = (lo + tol < d_free < hi - tol) and abs(d_free - prev[k]) < dd_max - tol
            if outside:
                assert limited[k] == 1, k
            elif inside:
                assert limited[k] == 0, k


def test_huge_force_drives_depth_down_at_the_rate_limit_to_the_minimum():
    """u <= 0: 20 kN against a 3 kN reference. Hand values: the depth falls 0.05 mm per sample."""
    params = make_params(initial_depth_mm=4.6)
    samples = run_open(Controller(params, Constant(3.0)), [20.0] * 20)
    d = col(samples, "d_cmd_mm")
    expected = np.maximum(4.6 - 0.05 * np.arange(1, 21), 4.17)
    np.testing.assert_allclose(d, expected, atol=1e-12)
    assert all(s.limited == 1 for s in samples)
    np.testing.assert_allclose(col(samples, "u"), expected**GAMMA, rtol=1e-14)


def test_nan_force_keeps_depth_within_limits():
    """A NaN reading (not produced by the plant; a broken sensor path) still keeps the depth safe."""
    params = make_params()
    forces = [3.7] * 5 + [float("nan")] + [3.7] * 20
    for precision in ("float64", "float32"):
        d = col(run_open(Controller(params, Constant(3.7), precision), forces), "d_cmd_mm")
        assert np.all((d >= min(4.17, float(F32(4.17)))) & (d <= max(4.8, float(F32(4.8)))))
        assert np.all(np.abs(np.diff(np.concatenate([[4.5], d]))) <= 0.05 + 1e-6)


def test_nan_force_anti_windup_invariant():
    params = make_params()
    forces = [3.7] * 5 + [float("nan")] + [3.7] * 20
    samples = run_open(Controller(params, Constant(3.7)), forces)
    # the NaN trips the range guard (NaN compares false with both limits): the weld stops there, the depth held
    assert samples[5].fault == 1 and all(s.fault == 0 for s in samples[:5])
    for s in samples[:5]:
        if s.limited:
            assert s.u == math.pow(s.d_cmd_mm, GAMMA)
        else:
            assert s.d_cmd_mm == math.pow(s.u, 1.0 / GAMMA)


# ================================================================ eqs. 26 and 27 from the log
BIG_STEPS = Steps([3.3, 2.6, 3.9, 3.0], [4.0, 4.0, 4.0, 4.0])  # big enough to hit the rate limit


def model_outputs_from_u(u_logged, n, model):
    """Delay-free and delayed model outputs driven by the logged u, from steady state at D0."""
    a1, a2, kb1, kb2 = model.a1, model.a2, PF * model.b1, PF * model.b2
    u0 = D0**GAMMA
    m0 = (model.b1 + model.b2) / (1.0 + a1 + a2) * PF * u0
    u = np.concatenate([[u0, u0], u_logged])  # u[j + 2] = u(j)
    y = np.empty(n + 2)
    y[0] = y[1] = m0
    for k in range(n):  # y(k) = -a1 y(k-1) - a2 y(k-2) + KB1 u(k-1) + KB2 u(k-2)
        y[k + 2] = -a1 * y[k + 1] - a2 * y[k] + kb1 * u[k + 1] + kb2 * u[k]
    y_free = y[2:]
    y_delayed = np.array([y_free[k - ND] if k >= ND else m0 for k in range(n)])
    return y_free, y_delayed


@pytest.mark.parametrize("model", ["eq16", "run3"])
def test_smith_predictor_corrector_e1_with_a_perfect_model(model):
    n, model = 160, MODELS[model]
    tr = perfect_loop(BIG_STEPS, n, model)
    lim = tr["limited"]
    assert 0 < lim.sum() < n  # the anti-windup path is exercised
    y_free, y_delayed = model_outputs_from_u(tr["u"], n, model)
    # the plant is the model: the filtered force is the delayed model output of the logged u,
    # which holds only because limited samples log the APPLIED depth's u
    np.testing.assert_allclose(tr["F_hat_kN"], y_delayed, atol=1e-9)
    # e1 = delay-free minus delayed model output (eq. 25)
    np.testing.assert_allclose(tr["e1_kN"], y_free - y_delayed, atol=1e-9)
    # eq. 26 as a filter: E1 = (KB1 z^-1 + KB2 z^-2) / (1 + a1 z^-1 + a2 z^-2) * (u(k) - u(k-nd))
    u = np.concatenate([[D0**GAMMA] * ND, tr["u"]])
    du = u[ND:] - u[:-ND]
    e1 = lfilter([0.0, PF * model.b1, PF * model.b2], [1.0, model.a1, model.a2], du)
    np.testing.assert_allclose(tr["e1_kN"], e1, atol=1e-9)
    # corrected error of step 4: e = r - f - e1
    np.testing.assert_allclose(tr["e_kN"], tr["r_kN"] - tr["F_hat_kN"] - tr["e1_kN"], atol=1e-12)


@pytest.mark.parametrize("model", ["eq16", "run3"])
@pytest.mark.parametrize("preview", [0, ND])
def test_control_law_eq27_from_logged_signals(preview, model):
    n, model = 160, MODELS[model]
    params = make_params(model, preview_samples=preview)
    ctrl = Controller(params, BIG_STEPS)
    plant = make_plant(model, seed=3, noise_std_kN=0.05)
    tr = closed_loop(ctrl, plant, n)
    u_raw, _ = raw_u_from_log(tr["u"], tr["e_kN"], params, BIG_STEPS)
    free = tr["limited"] == 0
    assert 20 < free.sum() < n
    np.testing.assert_allclose(tr["u"][free], u_raw[free], rtol=1e-12)
    # and by hand at one unsaturated sample, written out as eq. 27
    k = int(np.flatnonzero(free)[np.flatnonzero(free) > 3][0])
    rk = [BIG_STEPS.value_kN(k + preview + j) for j in (1, 0, -1, -2)]
    e, u, p = tr["e_kN"], tr["u"], params
    b1, b2, a1, a2 = PF * p.b1, PF * p.b2, p.a1, p.a2
    by_hand = (
        (b1 - b2) * u[k - 1] + b2 * u[k - 2] + rk[0] + (a1 - 1) * rk[1] + (a2 - a1) * rk[2] - a2 * rk[3]
        - p.g1 * e[k] - p.g2 * e[k - 1] - p.g3 * e[k - 2]
    ) / b1
    assert tr["u"][k] == pytest.approx(by_hand, rel=1e-12)


# ================================================================ closed loop with a perfect model
@pytest.mark.parametrize("model", ["eq16", "run3"])
def test_reference_step_response_is_a_pure_delay_of_nd_samples(model):
    n, k0, step, model = 150, 20, 0.005, MODELS[model]
    dc = model.dc_gain()
    assert dc == pytest.approx((model.b1 + model.b2) / (1 + model.a1 + model.a2), rel=1e-15)
    m0 = dc * PF * D0**GAMMA
    reference = Table([m0] * k0 + [m0 + step])
    tr = perfect_loop(reference, n, model)
    assert tr["limited"].sum() == 0
    f = tr["F_hat_kN"]
    r_delayed = np.array([reference.value_kN(k - ND) for k in range(n)])
    np.testing.assert_allclose(f, r_delayed, atol=1e-12)
    # exactly nd samples: still at m0 at k0 + nd - 1, at the new level at k0 + nd (not nd + 1)
    assert f[k0 + ND - 1] == pytest.approx(m0, abs=1e-12)
    assert f[k0 + ND] == pytest.approx(m0 + step, abs=1e-12)
    # u: jumps by step/(pf b1) at k0 - 1 (r(k+1) is known), settles at step/(pf dc) above u0
    u, u0 = tr["u"], D0**GAMMA
    assert np.all(u[: k0 - 1] == pytest.approx(u0, rel=1e-14))
    assert u[k0 - 1] - u0 == pytest.approx(step / (PF * model.b1), rel=1e-9)
    assert u[-1] - u0 == pytest.approx(step / (PF * dc), rel=1e-9)


def test_reference_step_with_preview_nd_has_no_lag():
    n, k0, step = 150, 20, 0.01
    reference = Table([M0] * k0 + [M0 + step])
    tr = perfect_loop(reference, n, preview_samples=ND)
    assert tr["limited"].sum() == 0
    np.testing.assert_allclose(tr["F_hat_kN"], [reference.value_kN(k) for k in range(n)], atol=1e-12)
    np.testing.assert_array_equal(tr["r_kN"], [reference.value_kN(k) for k in range(n)])


def disturbance_prediction(D, n):
    """f(k) - r = D + D (z^-nd g/(v a - g) step)(k): the designed polynomial of eq. 23 at work."""
    h = lfilter([0.0, G1, G2, G3], CHAR, np.ones(n))
    return D + D * np.concatenate([np.zeros(ND), h[: n - ND]])


def test_force_offset_response_follows_the_designed_closed_loop_polynomial():
    n, D = 160, 0.02
    tr = perfect_loop(Constant(M0), n, plant={"offset_kN": D})
    assert tr["limited"].sum() == 0
    err = tr["F_hat_kN"] - M0
    np.testing.assert_allclose(err, disturbance_prediction(D, n), atol=1e-12)
    # first nd + 1 samples carry the full offset, the correction starts after the delay
    np.testing.assert_allclose(err[: ND + 1], D, atol=1e-12)
    # the tail decays like the slowest designed pole exp(-T/0.9 s) = 0.8948
    ratios = err[41:80] / err[40:79]
    np.testing.assert_allclose(ratios, SLOWEST_POLE, rtol=1e-6)
    assert abs(err[-1]) < 1e-8


@pytest.mark.parametrize("offset_kN,gain_scale", [(0.3, 1.0), (-0.3, 1.0), (0.3, 1.15)])
def test_integral_action_rejects_a_constant_force_offset(offset_kN, gain_scale):
    """v(z) = z - 1: zero steady-state error of the filtered force, also with a process-gain error
    and the default (non steady-state) Kalman start."""
    n = 400
    ctrl = Controller(make_params(), Constant(3.3))
    plant = make_plant(offset_kN=offset_kN, gain_scale=gain_scale)
    tr = closed_loop(ctrl, plant, n)
    f = tr["F_hat_kN"]
    assert abs(f[0] - 3.3) > 0.02  # there was an error to reject
    assert np.max(np.abs(f[-50:] - 3.3)) < 1e-6
    # the depth settled where the plant (not the model) needs it: F = gs pf dc d^gamma + offset
    d_expected = ((3.3 - offset_kN) / (gain_scale * PF * DC)) ** (1.0 / GAMMA)
    assert tr["d_cmd_mm"][-1] == pytest.approx(d_expected, rel=1e-6)


def lag_minimising_mae(f, r, skip, max_lag=12):
    n = len(f)
    maes = [np.mean(np.abs(f[skip:] - r[skip - L : n - L])) for L in range(max_lag + 1)]
    return int(np.argmin(maes)), maes


def test_preview_removes_the_nd_lag_on_a_sinusoid():
    n, amp, freq = 300, 0.2, 0.2
    # starts at its peak, equal to the equilibrium force at D0, with zero slope: r(k < 0) = r(0)
    # is then (almost) consistent with the sine, so the start does not hit the rate limit
    reference = Sinusoid(M0 - amp, amp, freq, phase_deg=90.0)
    assert reference.value_kN(0) == M0
    r = np.array([reference.value_kN(k) for k in range(n)])

    plain = perfect_loop(reference, n)
    assert plain["limited"].sum() == 0
    f = plain["F_hat_kN"]
    # without preview: f(k) = r(k - nd) from the first sample on (the modelling trap)
    r_lagged = np.array([reference.value_kN(k - ND) for k in range(n)])
    np.testing.assert_allclose(f, r_lagged, atol=1e-11)
    lag, _ = lag_minimising_mae(f, r, skip=50)
    assert lag == ND
    # MAE of a pure nd lag over whole periods (50 samples), closed form:
    # r(k) - r(k-nd) = 2 A sin(pi f nd T) cos(2 pi f T (k - nd/2) + phase)
    kk = np.arange(50, 250)
    wave = np.cos(2 * math.pi * freq * T * (kk - ND / 2) + math.pi / 2)
    mae_closed = np.mean(np.abs(2 * amp * math.sin(math.pi * freq * ND * T) * wave))
    mae_plain = np.mean(np.abs(f[50:250] - r[50:250]))
    assert mae_plain == pytest.approx(mae_closed, rel=1e-9)
    assert mae_closed == pytest.approx(2 * amp * math.sin(0.1 * math.pi) * 2 / math.pi, rel=2e-3)

    pre = perfect_loop(reference, n, preview_samples=ND)
    assert pre["limited"][20:].sum() == 0
    fp = pre["F_hat_kN"]
    # preview: a start transient (the controller starts with r(p-1), r(p-2) as history while
    # the plant sits at r(0)): an initial-condition response, which decays like the slowest
    # designed pole 0.8948 per sample, then (almost) zero lag and error
    err = np.abs(fp - r)
    np.testing.assert_allclose(err[70:200:10] / err[60:190:10], SLOWEST_POLE**10, rtol=1e-3)
    assert np.max(err[150:]) < 1e-8
    lag, _ = lag_minimising_mae(fp, r, skip=50)
    assert lag == 0
    assert np.mean(np.abs(fp[50:250] - r[50:250])) < 1e-3 * mae_plain
