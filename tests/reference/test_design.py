"""Gain design (eqs. 17-24) against the numbers the paper prints."""

import cmath
import math

import numpy as np
import pytest

from fswgen.reference import paper
from fswgen.reference.design import (
    PAPER_GAIN_SPEC,
    PAPER_STATED_SPEC,
    DesignError,
    Gains,
    PoleSpec,
    characteristic_polynomial,
    closed_loop_poles_control,
    design,
    gains_for_poles,
)
from fswgen.reference.model import DynamicModel

EQ16 = DynamicModel(**paper.EQ16)


def sig(x, digits):
    """x rounded to `digits` significant digits."""
    return float(f"{x:.{digits}g}")


def test_default_spec_reproduces_printed_gains_to_their_digits():
    g = design(EQ16, PAPER_GAIN_SPEC.poles(0.1)).gains
    assert sig(g.g1, 2) == paper.GAINS["g1"]  # -0.74
    assert sig(g.g2, 4) == paper.GAINS["g2"]  # 0.6776
    assert sig(g.g3, 3) == paper.GAINS["g3"]  # -0.0232


def test_printed_gains_imply_tau_0p9_and_wn_20():
    """Invert eq. 23: the roots of v a - g with the printed gains are the poles the paper used."""
    c = characteristic_polynomial(EQ16, Gains(**paper.GAINS))
    roots = np.roots(c)
    real = [r.real for r in roots if abs(r.imag) < 1e-12]
    pair = [r for r in roots if r.imag > 1e-12]
    assert len(real) == 1 and len(pair) == 1
    tau = -0.1 / math.log(real[0])
    s = cmath.log(pair[0]) / 0.1
    wn, zeta = abs(s), -s.real / abs(s)
    # printed gains carry 2-4 digits, so the recovered spec is good to about 1%
    assert tau == pytest.approx(0.9, rel=0.01)
    assert wn == pytest.approx(20.0, rel=0.01)
    assert zeta == pytest.approx(0.9, rel=0.01)


def test_stated_spec_does_not_reproduce_printed_gains():
    """tau = 300 ms, wn = 30 rad/s, zeta = 0.9 at T = 0.1 s: the discrepancy, with numbers."""
    g = design(EQ16, PAPER_STATED_SPEC.poles(0.1)).gains
    # hand calculation: z1 = exp(-1/3) = 0.7165, z2,3 = exp(-2.7 +- 1.3077j) = 0.0174 +- 0.0650j
    z1 = math.exp(-0.1 / 0.3)
    zr = math.exp(-2.7) * math.cos(30 * math.sqrt(1 - 0.81) * 0.1)
    zm2 = math.exp(-5.4)
    c2 = -(z1 + 2 * zr)
    assert g.g1 == pytest.approx(paper.EQ16["a1"] - 1 - c2, abs=1e-12)
    assert g.g1 == pytest.approx(-1.0961, abs=1e-4)
    assert g.g3 == pytest.approx(-paper.EQ16["a2"] + z1 * zm2, abs=1e-12)
    assert abs(g.g1 - paper.GAINS["g1"]) > 0.3


def test_printed_eq24_is_the_gain_polynomial_with_two_digits_dropped():
    """Eq. 23 with the printed gains gives z^3 - 1.1076 z^2 + 0.2177 z - 0.0245; eq. 24 prints
    -1.076 and -0.00245. The z term matches, the other two lost a digit in print."""
    c = characteristic_polynomial(EQ16, Gains(**paper.GAINS))
    assert c[1] == pytest.approx(-1.1076, abs=1e-12)
    assert c[2] == pytest.approx(paper.EQ24_PRINTED[2], abs=1e-12)
    assert c[3] == pytest.approx(-0.0245, abs=1e-12)
    assert c[1] != pytest.approx(paper.EQ24_PRINTED[1], abs=1e-3)
    assert c[3] != pytest.approx(paper.EQ24_PRINTED[3], abs=1e-3)
    # and the default spec's polynomial matches eq. 23 to the printed digits of the z term
    d = design(EQ16, PAPER_GAIN_SPEC.poles(0.1))
    assert sig(d.desired_polynomial[2], 4) == paper.EQ24_PRINTED[2]


def test_achieved_poles_match_desired_and_python_control_agrees():
    poles = PAPER_GAIN_SPEC.poles(0.1)
    d = design(EQ16, poles)
    assert d.max_pole_error() < 1e-9
    ctl = sorted(closed_loop_poles_control(EQ16, d.gains), key=lambda z: (z.real, z.imag))
    want = sorted(poles, key=lambda z: (z.real, z.imag))
    assert len(ctl) == 3
    for a, b in zip(ctl, want):
        assert abs(a - b) < 1e-6


def test_pole_spec_mapping_by_hand():
    p = PoleSpec(tau_s=0.5, wn_rad_s=10.0, zeta=0.6).poles(0.1)
    assert p[0] == pytest.approx(math.exp(-0.2))
    # s = -6 +- 8j -> z = exp(-0.6) (cos 0.8 +- j sin 0.8)
    assert p[1] == pytest.approx(cmath.exp(complex(-0.6, 0.8)))
    assert p[2] == pytest.approx(p[1].conjugate())
    # zeta >= 1: two real poles s = -wn (zeta -+ sqrt(zeta^2 - 1))
    q = PoleSpec(tau_s=0.5, wn_rad_s=10.0, zeta=1.25).poles(0.1)
    assert sorted(z.real for z in q[1:]) == pytest.approx(sorted([math.exp(-0.5), math.exp(-2.0)]))


def test_unstable_or_unpaired_poles_refused():
    with pytest.raises(DesignError, match="unit circle"):
        gains_for_poles(EQ16, [1.05, 0.1, 0.2])
    with pytest.raises(DesignError, match="conjugate"):
        gains_for_poles(EQ16, [0.5, complex(0.1, 0.2), complex(0.1, 0.3)])


def test_models_the_law_cannot_use_are_refused():
    with pytest.raises(DesignError, match="b1"):
        design(DynamicModel(-0.8, 0.05, 0.0, 0.01, 5), PAPER_GAIN_SPEC.poles(0.1))
    with pytest.raises(DesignError, match="zero"):
        design(DynamicModel(-0.8, 0.05, 0.01, 0.02, 5), PAPER_GAIN_SPEC.poles(0.1))
    with pytest.raises(DesignError, match="stable"):
        design(DynamicModel(-2.1, 1.2, 0.01, 0.0, 5), PAPER_GAIN_SPEC.poles(0.1))


# ------------------------------------------------------------------ [design] method = "robust"
import tomllib  # noqa: E402
from dataclasses import replace  # noqa: E402
from fswgen.job import JOBS_DIR, JobError, load_job, validate  # noqa: E402


PAIRS = (("fig7_constant", "fig7_robust"), ("fig8_steps", "fig8_robust"), ("fig9_sine", "fig9_robust"))


def _raw(name):
    return tomllib.loads((JOBS_DIR / f"{name}.toml").read_text())


def test_robust_jobs_get_the_review_gains_and_paper_jobs_keep_theirs():
    for paper_job, robust_job in PAIRS:
        g = load_job(paper_job).design().gains
        assert (sig(g.g1, 2), sig(g.g2, 4), sig(g.g3, 3)) == (paper.GAINS["g1"], paper.GAINS["g2"], paper.GAINS["g3"])
        r = load_job(robust_job).design().gains
        # the robustness review's design: tau 1.5 s, wn 8 rad/s, zeta 1.0 (docs/design.md)
        assert (round(r.g1, 6), round(r.g2, 6), round(r.g3, 6)) == (-0.013435, -0.147297, 0.141176)
        assert load_job(robust_job).pole_spec() == PoleSpec(1.5, 8.0, 1.0)


def test_robust_job_differs_from_its_paper_job_only_in_the_design():
    for paper_job, robust_job in PAIRS:
        a, b = _raw(paper_job), _raw(robust_job)
        assert b.pop("design") == {"method": "robust"}
        for s in (a, b):
            s["job"] = {k: v for k, v in s["job"].items() if k == "target"}
        assert a == b


def test_robust_method_refuses_explicit_poles_and_impossible_bounds():
    raw = _raw("fig7_robust")
    raw["design"]["poles"] = [[0.9, 0.0], [0.5, 0.0], [0.5, 0.0]]
    with pytest.raises(JobError, match=r"design\.poles: not used with design\.method = \"robust\""):
        validate(raw, "x.toml")
    raw = _raw("fig7_robust")
    raw["design"]["rho_max"] = 0.9  # below the minimax 0.9497 of the review: no design can meet it
    with pytest.raises(JobError, match=r"x\.toml: design: no specification of the robust search"):
        validate(raw, "x.toml")
    raw["design"]["rho_max"] = 1.2
    with pytest.raises(JobError, match=r"design\.rho_max: must be < 1"):
        validate(raw, "x.toml")


def test_robust_method_without_run1_is_faster():
    # rho_max is the only robust key; a looser bound lets the search take a faster tau
    raw = _raw("fig7_robust")
    raw["design"]["rho_max"] = 0.99
    spec = validate(raw, "x.toml").pole_spec()
    assert spec.tau_s < 1.5 and spec.zeta == 1.0


def test_every_weld_module_states_the_robust_verdict():
    from fswgen.codegen.render import render

    for name, worst, verdict in (
            ("fig7_constant", "1.2421 (run 5, nd 4, filtered)", "26 unstable, 37 above 0.97: FAIL"),
            ("fig9_robust", "0.9604 (run 1, nd 6, raw)", "0 unstable, 0 above 0.97: ok")):
        text = render(load_job(name))
        head = text[: text.index("CONST num")]
        assert f"worst rho {worst}" in head and verdict in head
        assert "Nominal loop, filtered: delay margin" in head and "Ms " in head
    assert "Nominal loop, filtered: delay margin 1.94 s (19.4 samples), Ms 1.49" in render(load_job("fig8_robust"))
    assert "Desired poles: tau 1.5 s, wn 8 rad/s, zeta 1" in render(load_job("fig8_robust"))


def test_robust_module_byte_identical_across_processes():
    import subprocess
    import sys

    code = ("from fswgen.job import load_job; from fswgen.codegen.render import render; import hashlib;"
            "print(hashlib.sha256(render(load_job('fig9_robust')).encode()).hexdigest())")
    outs = {subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
            for _ in range(2)}
    assert len(outs) == 1


# ------------------------------------------------------------------ what robustness costs (the review's table)
def _sim(job, seed, preview=0, **plant):
    from fswgen.reference.simulate import closed_loop, trace_metrics

    ctrl = job.controller(preview_samples=preview)
    pl = job.plant(seed=seed)
    if plant:
        pl = type(pl)(pl.model, pl.static, pl.v_mm_s, pl.spindle_krpm, replace(pl.config, **plant), seed=seed)
    tr = closed_loop(ctrl, pl, job.samples())
    return tr, trace_metrics(tr, ctrl.params)


def test_fig9_mae_with_preview_5_over_seeds_0_to_9():
    # the review's figures: 0.065 kN (paper) vs 0.054 kN (robust), filtered force, seeds 0-9
    for name, mae in (("fig9_sine", 0.065), ("fig9_robust", 0.054)):
        job = load_job(name)
        got = np.mean([_sim(job, s, preview=5)[1]["mae_kN"] for s in range(10)])
        assert got == pytest.approx(mae, abs=0.001)


def test_fig8_settling_noise_free_steps_held_15_s():
    # the review's figures: settling 4.1 s vs 6.1 s (2 % band, from each step, noise-free, fig8's gain 1.1,
    # each step held 15 s)
    from fswgen.reference.tracking_controller import Controller
    from fswgen.reference.metrics import step_metrics
    from fswgen.reference.plant import Plant
    from fswgen.reference.reference_signals import make_reference
    from fswgen.reference.simulate import closed_loop

    for name, lo, hi in (("fig8_steps", 4.0, 4.3), ("fig8_robust", 6.0, 6.2)):
        job = load_job(name)
        levels = job["reference"]["levels_kN"]
        ref = make_reference({"kind": "steps", "levels_kN": levels, "durations_s": [15.0] * len(levels)}, 0.1)
        pl = job.plant()
        plant = Plant(pl.model, pl.static, pl.v_mm_s, pl.spindle_krpm,
                      replace(pl.config, noise_std_kN=0.0, ripple_amplitude_kN=0.0))
        tr = closed_loop(Controller(job.controller_params(), ref), plant, int(15.0 * len(levels) / 0.1))
        settle = [s["settling_time_s"] for s in step_metrics(tr["r_kN"], tr["F_hat_kN"], 0.1)]
        assert len(settle) == len(levels) - 1 and all(lo <= t <= hi for t in settle), settle
