"""The open-loop plunge-depth step test used to identify the model (section III, Fig. 3)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

from fswgen.reference.tracking_controller import (
    FAULT_CORR_MISMATCH, FAULT_FORCE_MAX, FAULT_NONE, FAULT_SAMPLE_ERROR, FAULT_SENSOR_RANGE, Y_LOGGABLE_KN,
    Y_UNREADABLE_KN, SampleError, force_reading_f32, rate_limit_per_sample_mm,
)
from fswgen.reference.f32 import f32


@dataclass(frozen=True)
class StepSchedule:
    """Depth segments at constant v and spindle speed, rate limited like the weld (section V)."""

    depth_levels_mm: tuple[float, ...]
    durations_s: tuple[float, ...]
    T_s: float
    depth_rate_mm_s: float
    initial_depth_mm: float

    def boundaries(self) -> list[int]:
        """End sample (exclusive) of each segment: round(cumulative duration / T_s)."""
        cum, ends = 0.0, []
        for dur in self.durations_s:
            cum += dur
            ends.append(int(round(cum / self.T_s)))
        return ends

    def depths_f32(self, n: int) -> list[float]:
        """Depth commanded at samples 0..n-1 in float32: the segment's level, then the rate limit."""
        levels = [f32(v) for v in self.depth_levels_mm]
        ends = self.boundaries()
        dd_max = rate_limit_per_sample_mm(self.depth_rate_mm_s, self.T_s)  # the module's DD_MAX
        d_prev = f32(self.initial_depth_mm)
        out = []
        for k in range(n):
            d = next((lv for lv, e in zip(levels, ends) if k < e), levels[-1])
            dd = f32(d - d_prev)
            if dd > dd_max:
                d = f32(d_prev + dd_max)
            elif dd < -dd_max:
                d = f32(d_prev - dd_max)
            d_prev = d
            out.append(d)
        return out


class StepRow(NamedTuple):
    """One logged sample of the step test (float32, as the module computes it)."""

    k: int
    t_s: float
    F_raw_kN: float
    d_cmd_mm: float


@dataclass
class StepRun:
    rows: list[StepRow]
    writes_mm: list[float]  # every path-correction offset written, in order
    forces_kN: list[float]  # the force measured at each sample
    fault: tuple[int, int] | None  # (FAULT_* code, sample) when a guard or the CorrRead check stopped it


def run_steptest(schedule: StepSchedule, wiring, plant, samples: int, *, sensor_min_kN: float, sensor_max_kN: float,
                 force_abort_kN: float, corr_tol_mm: float, corr_reading: str | None = None) -> StepRun:
    """The reference model of the step-test module on a plant, through the robot's path correction
    (fswgen.reference.cell.Actuator, CorrWrite reading ``corr_reading``, default the wiring's).

    The guards (sensor range, force maximum) end it with the depth held, and so does the CorrRead
    check (fault 4) and a reading the module's scaling overflows on (fault 6, the TRAP's ERROR handler:
    the last reading logged), as in a weld.
    """
    from fswgen.reference.cell import Actuator

    depths = schedule.depths_f32(samples)
    scale, offset = f32(wiring.force_scale_kN_per_V), f32(wiring.force_offset_kN)
    T = f32(schedule.T_s)
    smin, smax, fmax = f32(sensor_min_kN), f32(sensor_max_kN), f32(force_abort_kN)
    plant.reset(wiring.depth0_mm)
    act = Actuator(wiring, corr_reading)
    rows, forces, fault = [], [], None
    d_prev, y = f32(wiring.depth0_mm), 0.0
    for k in range(samples):
        force = plant.measure_kN()
        forces.append(force)
        code = FAULT_NONE
        try:
            y = force_reading_f32(scale, offset, wiring.sensor_input(force))
        except SampleError:
            code = FAULT_SAMPLE_ERROR
        if code != FAULT_NONE:
            pass  # the TRAP's ERROR handler: no guard runs, the last reading is logged
        elif not (smin <= y <= smax):
            code = FAULT_SENSOR_RANGE
            if not abs(y) < f32(Y_LOGGABLE_KN):
                y = f32(Y_UNREADABLE_KN)
        elif y > fmax:
            code = FAULT_FORCE_MAX
        if code == FAULT_NONE and not act.write_checked(depths[k], d_prev, corr_tol_mm):
            code = FAULT_CORR_MISMATCH
        d = depths[k] if code == FAULT_NONE else d_prev
        rows.append(StepRow(k, f32(k * T), y, d))
        if code != FAULT_NONE:
            fault = (code, k)
            break
        plant.command_depth_mm(act.depth_mm())
        plant.advance()
        d_prev = d
    return StepRun(rows, act.writes_mm, forces, fault)
