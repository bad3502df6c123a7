"""The correction-direction test in air: what its module must log and write (float32, as the module computes it).

Before the first weld on a new cell the tool runs along the weld path at a test height above the plate, spindle
off, while the module steps the path correction 0, +step, 0, -step, 0 along the depth (each held hold_s, rate
limited like the weld, section V). A dial gauge on the tool shows which way +step moves it: into the plate under
the job's robot.corr_sign, or away from it, in which case the weld's depth loop would be positive feedback.

The force in air is the sensor's zero and noise (the simulated plant above the surface: its offset, ripple and
noise, no process force); a reading that leaves the first one by more than contact_kN is contact or a wiring
fault and stops the test, as does a reading outside the sensor's range (both signs: in air the reading is about
0) and the CorrRead check after CorrWrite (fault 4), as in the other kinds.

The robot's z (CRobT, at the start of each sample, before that sample's CorrWrite) is logged for the record:
whether a real controller's CRobT includes the path correction is not documented. The virtual controller's
does, so the model's z is the path's height plus the correction the robot holds.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

from fswgen.reference.f32 import f32
from fswgen.reference.module_contract import (
    FAULT_CONTACT, FAULT_CORR_MISMATCH, FAULT_NONE, FAULT_SAMPLE_ERROR, FAULT_SENSOR_RANGE, LOG_COLUMNS, Y_LOGGABLE_KN,
    Y_UNREADABLE_KN,
)
from fswgen.reference.reference_run import ReferenceRun
from fswgen.reference.tracking_controller import SampleError, force_reading_f32, rate_limit_per_sample_mm

#: the offsets of the test in units of the step, each held for one phase; the last holds to the path's end
PHASES = (0, 1, 0, -1, 0)


@dataclass(frozen=True)
class CorrSchedule:
    """The correction steps along the depth: PHASES times step_mm, each held hold_s, rate limited."""

    step_mm: float
    hold_s: float
    T_s: float
    depth_rate_mm_s: float
    test_depth_mm: float  # D0: minus the test height (a depth above the surface is negative)

    @property
    def hold_samples(self) -> int:
        """CT_HOLD: the samples of each phase, round(hold_s / T_s)."""
        return int(round(self.hold_s / self.T_s))

    def offset_f32(self, k: int) -> float:
        """The offset the schedule asks for at sample k (the module's OffsetAt), before the rate limit."""
        phase = min(k // self.hold_samples, len(PHASES) - 1)
        return f32(PHASES[phase] * f32(self.step_mm))

    def depths_f32(self, n: int) -> list[float]:
        """The depth commanded at samples 0..n-1: D0 + the offset, rate limited (the module's DD_MAX)."""
        d0 = f32(self.test_depth_mm)
        dd_max = rate_limit_per_sample_mm(self.depth_rate_mm_s, self.T_s)
        d_prev, out = d0, []
        for k in range(n):
            d = f32(d0 + self.offset_f32(k))
            dd = f32(d - d_prev)
            if dd > dd_max:
                d = f32(d_prev + dd_max)
            elif dd < -dd_max:
                d = f32(d_prev - dd_max)
            out.append(d)
            d_prev = d
        return out


class CorrRow(NamedTuple):
    """One logged sample of the correction test."""

    k: int
    t_s: float
    corr_mm: float
    F_raw_kN: float
    z_robot_mm: float


def run_corrtest(schedule: CorrSchedule, wiring, plant, samples: int, *, path_height_mm: float, sensor_max_kN: float,
                 contact_kN: float, corr_tol_mm: float, corr_reading: str | None = None) -> ReferenceRun:
    """The correction-test module on a plant in air, through the robot's path correction (CorrWrite reading
    ``corr_reading``, default the wiring's), as what it must log and write. path_height_mm: the traverse's
    height along the correction axis in the work object (float32, the module's Offs of P_START by CORR_SIGN * D0)."""
    from fswgen.reference.cell import Actuator

    depths = schedule.depths_f32(samples)
    d0 = f32(wiring.depth0_mm)
    scale, offset = f32(wiring.force_scale_kN_per_V), f32(wiring.force_offset_kN)
    T, smax, contact = f32(schedule.T_s), f32(sensor_max_kN), f32(contact_kN)
    plant.reset(wiring.depth0_mm)
    act = Actuator(wiring, corr_reading)
    rows, forces, fault = [], [], None
    d_prev, y_air, y, z_robot = d0, None, 0.0, 0.0
    for k in range(samples):
        force = plant.measure_kN()
        forces.append(force)
        code = FAULT_NONE
        try:
            y = force_reading_f32(scale, offset, wiring.sensor_input(force))
            z_robot = f32(path_height_mm + act.total_mm)
        except SampleError:
            # the TRAP's ERROR handler: the last reading and robot position logged, the offset held
            code = FAULT_SAMPLE_ERROR
        if code != FAULT_NONE:
            pass  # the TRAP's ERROR handler: no guard runs, the last reading is logged
        elif not abs(y) <= smax:
            code = FAULT_SENSOR_RANGE
            if not abs(y) < f32(Y_LOGGABLE_KN):
                y = f32(Y_UNREADABLE_KN)
        else:
            if y_air is None:
                y_air = y
            if abs(f32(y - y_air)) > contact:
                code = FAULT_CONTACT
        if code == FAULT_NONE and not act.write_checked(depths[k], d_prev, corr_tol_mm):
            code = FAULT_CORR_MISMATCH
        d = depths[k] if code == FAULT_NONE else d_prev
        rows.append(CorrRow(k, f32(k * T), f32(d - d0), y, z_robot))
        if code != FAULT_NONE:
            fault = (code, k)
            break
        plant.command_depth_mm(act.depth_mm())
        plant.advance()
        d_prev = d
    return ReferenceRun(LOG_COLUMNS["corrtest"], rows, act.writes_mm, forces, fault)
