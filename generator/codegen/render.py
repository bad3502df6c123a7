"""Render a validated job into a RAPID module (text). Nothing here writes files.

One Jinja environment (StrictUndefined, LF, trim/lstrip blocks, the ``num``
and ``rstr`` filters); the templates in ``templates/`` hold the code, this
module computes the data they print. Every name and string a job supplies is
checked for the target before rendering (a bad one is a JobError naming the
key); the rendered text is then scanned and every identifier in it checked
again (length per target, reserved words, case-insensitive uniqueness).

Contract with reference/tracking_controller.py: the weld module's constants are
``ControllerParams.literals()`` under the same names, its TRAP performs
``Controller.step`` statement by statement in float32. What the module promises
beyond the code (constant comments, log columns and decimals, ``# key`` lines,
names, fault messages, pendant texts) is fswgen.reference.module_contract,
which the templates read as ``contract``; nothing here restates it.
"""

from __future__ import annotations

import textwrap
import jinja2

from fswgen.reference import module_contract as contract
from fswgen.reference.module_contract import CORR_TOL_MM, TRAVERSE_SEGMENT_S
from fswgen.reference.steptest import StepSchedule

from fswgen import __version__, project
from fswgen.job import Job, JobError
from fswgen.job.checks import check_log_file
from fswgen.project import templates_dir
from fswgen.codegen.rapid_format import (
    MAX_STRING,
    TARGETS,
    DuplicateNameError,
    RapidFormatError,
    check_identifier,
    rapid_num,
    rapid_string,
    scan_identifiers,
)
from fswgen.reference import reference_signals as refs
from fswgen.reference.tracking_controller import rate_limit_per_sample_mm

_ENV: jinja2.Environment | None = None


def environment() -> jinja2.Environment:
    """The one Jinja environment of the generator."""
    global _ENV
    if _ENV is None:
        env = jinja2.Environment(
            loader=jinja2.FileSystemLoader(str(templates_dir())),
            undefined=jinja2.StrictUndefined,
            trim_blocks=True,
            lstrip_blocks=True,
            keep_trailing_newline=True,
            newline_sequence="\n",
            autoescape=False,
        )
        env.filters["num"] = rapid_num
        env.filters["rstr"] = rapid_string
        env.globals["contract"] = contract
        _ENV = env
    return _ENV


class RenderError(RuntimeError):
    """The templates produced something that is not valid RAPID for the target (a generator bug)."""


# --------------------------------------------------------------------------- helpers
def job_label(job: Job) -> str:
    """The job file as written in the header: relative to its project (fswgen.project.job_label)."""
    return project.job_label(job.path)


def _err(job: Job, key: str, exc: Exception) -> JobError:
    msg = str(exc)
    if ": " in msg and msg.split(": ", 1)[0] == key:
        msg = msg.split(": ", 1)[1]
    return JobError(job.path, key, msg)


def _ident(job: Job, key: str, name: str, *, declared: bool) -> str:
    try:
        return check_identifier(name, job.target, key, declared=declared)
    except RapidFormatError as exc:
        raise _err(job, key, exc) from None


def _text(job: Job, key: str, text: str) -> str:
    """A job string printed in a comment: printable ASCII, one line."""
    for ch in text:
        if not (" " <= ch <= "~"):
            raise JobError(job.path, key, f"character {ch!r} is not printable ASCII (comments and strings are ASCII)")
    return text


def _rstr(job: Job, key: str, text: str) -> str:
    try:
        return rapid_string(text, key)
    except RapidFormatError as exc:
        raise _err(job, key, exc) from None


def _nums(job: Job, key: str, values) -> list[str]:
    try:
        return [rapid_num(v) for v in values]
    except RapidFormatError as exc:
        raise JobError(job.path, key, str(exc)) from None


def _string_chunks(text: str) -> list[str]:
    return [text[i:i + MAX_STRING] for i in range(0, len(text), MAX_STRING)] or [""]


def log_writes(columns, decimals=contract.LOG_DECIMALS) -> list[list[str]]:
    """The columns of each Write statement of one log line (include/log.j2 ``log_sample``).

    A value is assumed to print in at most 1 + LOG_INT_DIGITS + 1 + decimals
    characters, and a comma follows every value but the last, so that the string
    expression of each Write stays within MAX_STRING characters.
    """
    def width(dec: int) -> int:
        return 1 + contract.LOG_INT_DIGITS + (1 + dec if dec else 0)

    writes, cur, used = [], [], 0
    for i, name in enumerate(columns):
        need = width(decimals[name]) + (1 if i < len(columns) - 1 else 0)
        if cur and used + need > MAX_STRING:
            writes.append(cur)
            cur, used = [], 0
        cur.append(name)
        used += need
    writes.append(cur)
    return writes


def _robot(job: Job, target: str) -> dict:
    device = job.log_device
    if device is None:
        if target == "s4c":
            raise JobError(job.path, "robot.log_device",
                           "required for target s4c (HOME: is an IRC5 device; S4C has e.g. ram1disk: or flp1:)")
        device = contract.LOG_DEVICE_DEFAULT
    elif target == "s4c" and device.upper() == contract.LOG_DEVICE_DEFAULT:
        raise JobError(job.path, "robot.log_device", "HOME: does not exist on s4c; set the S4C device (e.g. ram1disk:)")
    check_log_file(job)  # load checked it; a job changed since must not reach the template unchecked
    log_file = job.log_file
    path, wiring = job.robot_path, job.wiring()
    return {
        "signal": _ident(job, "robot.force_signal", job.force_signal, declared=False),
        "tool": _ident(job, "robot.tool", job.tool, declared=False),
        "wobj": _ident(job, "robot.wobj", job.wobj, declared=False),
        "axis": wiring.corr_axis,
        "sign": wiring.corr_sign,
        "mode": wiring.corr_mode,
        "start_pos": _nums(job, "robot.start_mm", path.start_mm),
        "end_pos": _nums(job, "robot.end_mm", path.end_mm),
        "rot": _nums(job, "robot.orient_quat", path.orient_quat),
        "conf": [str(int(c)) for c in path.robconf],
        "speeds": {
            "V_TRAVEL": path.travel_speed_mm_s,
            # plunge and the way out of the plate: never faster than the depth rate limit
            "V_PLUNGE": plunge_speed_mm_s(job),
            "V_WELD": job.v_mm_s,
            "V_RETRACT": path.retract_speed_mm_s,
        },
        "approach_mm": path.approach_height_mm,
        "dwell_s": path.dwell_s,
        # checked here, so that a name RAPID cannot hold is a JobError naming the key
        "device": _checked_string(job, "robot.log_device", device),
        "file": _checked_string(job, "robot.log_file", log_file),
        "log_required": bool(job.log_required),
        **_traverse_segments(job),
    }


def traverse_segments(job: Job) -> int:
    """TRAV_N: the fewest equal segments of at most TRAVERSE_SEGMENT_S the traverse takes."""
    import math

    return max(1, math.ceil(job.traverse_s / TRAVERSE_SEGMENT_S - 1e-9))


def _traverse_segments(job: Job) -> dict:
    """The traverse as TRAV_N equal segments of at most TRAVERSE_SEGMENT_S: the step per segment
    along each axis (the last segment ends on P_END itself)."""
    path = job.robot_path
    start, end = path.start_mm, path.end_mm
    n = traverse_segments(job)
    steps = [(e - s) / n for s, e in zip(start, end)]
    return {"trav_n": n, "trav_steps": [rapid_num(st) for st in steps]}


def _cell_common(job: Job, ctx: dict) -> None:
    """Context both kinds of module share: the cell, and how the log's ERROR handler writes."""
    ctx["robot"] = _robot(job, ctx["target"])
    # one string holds at most MAX_STRING characters, whatever the name's length
    ctx["open_error_joined"] = len(contract.PENDANT["log_open_failed"]) + len(ctx["robot"]["file"]) <= MAX_STRING
    # the CorrRead check after CorrWrite (fault 4)
    ctx["corr_tol"] = rapid_num(CORR_TOL_MM)
    ctx["log_header"] = _string_chunks(contract.LOG_SEPARATOR.join(contract.LOG_COLUMNS[job.kind]))
    ctx["log_writes"] = log_writes(contract.LOG_COLUMNS[job.kind])


def plunge_speed_mm_s(job: Job) -> float:
    """The speed of the plunge and of the retract out of the plate: within the depth rate limit."""
    return job.plunge_speed_mm_s


def _checked_string(job: Job, key: str, text: str) -> str:
    """text, which the templates write as a RAPID string (rstr): JobError naming the key when it cannot be one."""
    _rstr(job, key, text)
    return text


def _key_lines(job: Job, values: dict[str, str], extra: list[tuple[str, str]] = ()) -> list[str]:
    """The log's ``# key=value`` lines: the contract's keys of the job's kind in its order, then ``extra``."""
    if list(values) != list(contract.LOG_KEYS[job.kind]):  # pragma: no cover - a generator bug
        raise RenderError(f"log keys {list(values)} are not the contract's {contract.LOG_KEYS[job.kind]}")
    return [_checked_string(job, "job.name" if key == "job" else f"log line {key}",
                            contract.LOG_KEY_LINE.format(key=key, value=value))
            for key, value in [*values.items(), *extra]]


def _common(job: Job, kind_title: str) -> dict:
    target = job.target
    if target not in TARGETS:  # pragma: no cover - the schema restricts it
        raise JobError(job.path, "job.target", f"unknown target {target!r}")
    module = job.module_name  # checked at load (generator/job/checks.py _check_names)
    name = _text(job, "job.name", job.name)
    desc = _text(job, "job.description", job.description)
    label = _text(job, "job file", job_label(job))
    return {
        "target": target,
        "target_header": TARGETS[target].header,
        "module": module,
        "entry": job.entry_routine,
        "standalone": job.standalone,
        "job_label": label,
        "job_hash": job.source_hash,
        "job_name": name,
        "kind_title": kind_title,
        "description": textwrap.wrap(desc, 90) if desc else [],
        "process": {"v_mm_s": job.v_mm_s, "spindle_rpm": job.spindle_rpm},
        "limits": job.limits,
        "robust_lines": [],
    }


# --------------------------------------------------------------------------- reference FUNC
def _periodic(consts, period: int | None) -> list[tuple[str, str]]:
    """A periodic reference's constants as literals, and REF_PERIOD (samples) when it repeats."""
    out = [(name, rapid_num(v)) for name, v in consts]
    return out + [("REF_PERIOD", str(period))] if period else out


def _reference(job: Job, ref) -> dict:
    """Constants and kind of the RefAt FUNC (the value_f32 order of reference/reference_signals.py)."""
    key = "reference"
    if isinstance(ref, refs.Constant):
        return {"kind": "constant", "consts": [("REF_LEVEL", rapid_num(ref.level_kN))]}
    if isinstance(ref, refs.Steps):
        return {
            "kind": "steps",
            "n": len(ref.levels_kN),
            "ends": _nums(job, f"{key}.durations_s", ref.boundaries),
            "levels": _nums(job, f"{key}.levels_kN", ref.levels_kN),
        }
    if isinstance(ref, refs.Sinusoid):
        consts = [("REF_MEAN", ref.mean_kN), ("REF_AMP", ref.amplitude_kN),
                  ("REF_DEG_K", 360.0 * ref.frequency_Hz * ref.T_s), ("REF_PHASE", ref.phase_deg)]
        return {"kind": "sinusoid", "consts": _periodic(consts, ref.period_samples), "period": ref.period_samples}
    if isinstance(ref, refs.Triangle):
        consts = [("REF_MEAN", ref.mean_kN), ("REF_AMP", ref.amplitude_kN),
                  ("REF_CYC_K", ref.frequency_Hz * ref.T_s), ("REF_PHASE", ref.phase_deg / 360.0)]
        return {"kind": "triangle", "consts": _periodic(consts, ref.period_samples), "period": ref.period_samples}
    if isinstance(ref, refs.Table):
        return {
            "kind": "table",
            "n": len(ref.values_kN),
            "table_values": _nums(job, f"{key}.values_kN", ref.values_kN),
            "hold_last": ref.hold_last,
        }
    raise JobError(job.path, "reference.kind", f"no RAPID form for reference {type(ref).__name__}")


# --------------------------------------------------------------------------- weld module
def weld_context(job: Job) -> dict:
    ctx = _common(job, "FSW axial-force controller")
    params = job.controller_params()
    consts = params.literals()
    try:
        ctx["consts"] = [(name, rapid_num(value)) for name, value in consts.items()]
    except RapidFormatError as exc:
        raise JobError(job.path, "design", f"a controller constant cannot be written: {exc}") from None
    nd, preview = params.nd, params.preview_samples
    ref = job.reference_signal()
    des = job.design()
    spec = job.pole_spec()  # the job's, or the robust search's: the header states it
    d = {"poles": job.explicit_poles} if spec is None else {
        "poles": None, "tau_s": spec.tau_s, "wn_rad_s": spec.wn_rad_s, "zeta": spec.zeta}
    from fswgen.analysis.robustness import header_lines

    ctx["robust_lines"] = [_text(job, "design", line) for line in header_lines(job)]
    ctx.update(
        nd=nd,
        preview=preview,
        ref=_reference(job, ref),
        ref_text=_text(job, "reference", ref.describe()),
        model=job.dynamic_model(),
        static=job.static_model(),
        process_factor=job.process_factor(),
        gains=des.gains,
        desired=d,
        desired_poles=des.desired_poles,
        achieved_poles=des.achieved_poles,
        filt={"R": params.kalman_R_kN2, "Q": params.kalman_Q_kN2, "lam": params.kalman_lambda_per_s},
    )
    ctx["const_docs"] = {**contract.CONST_DOCS["weld"], **contract.REFERENCE_CONST_DOCS[ctx["ref"]["kind"]]}
    _cell_common(job, ctx)
    g = job.guards
    ctx["guards"] = {"frozen_n": g.frozen_samples, "late_s": rapid_num(g.late_sample_s)}
    ctx["log_key_lines"] = _key_lines(job, {
        "job": ctx["job_name"], "hash": job.source_hash, "module": ctx["module"],
        "generator": f"fswgen {__version__}", "target": ctx["target"], "kind": job.kind,
        "v_mm_s": rapid_num(job.v_mm_s), "spindle_rpm": rapid_num(job.spindle_rpm),
        "T_s": rapid_num(params.T_s), "nd": str(nd), "preview_samples": str(preview),
        "initial_depth_mm": rapid_num(params.initial_depth_mm), "reference": ref.kind,
    })
    return ctx


# --------------------------------------------------------------------------- step-test module
def steptest_context(job: Job) -> dict:
    ctx = _common(job, "FSW plunge-depth step test (open loop)")
    schedule = job.step_schedule()
    levels, durations, T_s = schedule.depth_levels_mm, schedule.durations_s, schedule.T_s
    ends = schedule.boundaries()
    d0 = job.initial_depth_mm
    wiring, g = job.wiring(), job.guards
    consts = [
        ("T_S", T_s),
        ("D0", d0),
        ("DD_MAX", rate_limit_per_sample_mm(schedule.depth_rate_mm_s, T_s)),
        ("F_SCALE", wiring.force_scale_kN_per_V),
        ("F_OFFSET", wiring.force_offset_kN),
        ("SENSOR_MIN", g.sensor_min_kN),
        ("SENSOR_MAX", g.sensor_max_kN),
        ("F_ABORT", g.force_abort_kN),
    ]
    ctx["consts"] = [(n, rapid_num(v)) for n, v in consts]
    ctx["const_docs"] = contract.CONST_DOCS["steptest"]
    ctx["segments"] = [(rapid_num(lv), rapid_num(dur)) for lv, dur in zip(levels, durations)]
    ctx["st"] = {
        "n": len(levels),
        "ends": [str(e) for e in ends],
        "levels": _nums(job, "steptest.depth_levels_mm", levels),
        "seconds": sum(durations),
    }
    _cell_common(job, ctx)
    ctx["guards"] = {"smin": rapid_num(g.sensor_min_kN), "smax": rapid_num(g.sensor_max_kN),
                     "fmax": rapid_num(g.force_abort_kN)}
    segments = [(contract.STEPTEST_SEGMENT_KEY.format(n=i + 1),
                 contract.STEPTEST_SEGMENT_VALUE.format(depth_mm=lv, duration_s=dur))
                for i, (lv, dur) in enumerate(ctx["segments"])]
    ctx["log_key_lines"] = _key_lines(job, {
        "job": ctx["job_name"], "hash": job.source_hash, "module": ctx["module"],
        "generator": f"fswgen {__version__}", "target": ctx["target"], "kind": job.kind,
        "v_mm_s": rapid_num(job.v_mm_s), "spindle_rpm": rapid_num(job.spindle_rpm),
        "T_s": rapid_num(T_s), "initial_depth_mm": rapid_num(d0),
    }, segments)
    return ctx


def steptest_schedule(job: Job) -> StepSchedule:
    return job.step_schedule()


def steptest_boundaries(job: Job) -> list[int]:
    return steptest_schedule(job).boundaries()


def steptest_depths_f32(job: Job, n: int) -> list[float]:
    """The depth the step-test TRAP commands at samples 0..n-1 (fswgen.reference.steptest)."""
    return steptest_schedule(job).depths_f32(n)


# --------------------------------------------------------------------------- entry point
TEMPLATE_OF_KIND = {"weld": "weld.mod.j2", "steptest": "steptest.mod.j2"}


def render(job: Job) -> str:
    """The module text of a job. JobError for a job the target cannot express."""
    kind = job.kind
    ctx = weld_context(job) if kind == "weld" else steptest_context(job)
    try:
        text = environment().get_template(TEMPLATE_OF_KIND[kind]).render(**ctx)
    except jinja2.TemplateNotFound as exc:  # an installation without its data files
        raise RenderError(f"{templates_dir() / exc.name}: cannot read: no such template") from None
    target = ctx["target"]
    try:
        declared = scan_identifiers(text, target)
    except DuplicateNameError as exc:
        if exc.name.lower() == ctx["module"].lower():
            raise JobError(job.path, "job file name", f"{ctx['module']!r} (the module's name) is also a name inside"
                           " the module") from None
        if exc.name.lower() == ctx["entry"].lower():
            key = job.entry_key
            raise JobError(job.path, key, f"{ctx['entry']!r} (the entry routine) is also a name inside the module") from None
        raise RenderError(f"{job_label(job)}: {exc}") from None
    except RapidFormatError as exc:
        raise RenderError(f"{job_label(job)}: {exc}") from None
    for key, name in (("robot.force_signal", ctx["robot"]["signal"]), ("robot.tool", ctx["robot"]["tool"]),
                      ("robot.wobj", ctx["robot"]["wobj"])):
        if name.lower() in declared:
            raise JobError(job.path, key, f"{name!r} is also a name the module declares")
    if "\r" in text or not text.endswith("\n"):
        raise RenderError(f"{job_label(job)}: line endings")
    return text
