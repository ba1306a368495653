"""Lateral-velocity derailment detection, one sample at a time or over a whole recording.

:class:`Detector` chains the three pure pieces, per sample: the input guard
(:mod:`~wheelclimb_diag.sample_checks`), the lateral-velocity estimator
(:mod:`~wheelclimb_diag.lateral_velocity`) and the peak counter
(:mod:`~wheelclimb_diag.peak_counter`). The diagnostics node and the ``detect`` command both call
:meth:`Detector.step`, so the node's alarms equal :func:`detect`'s on the same samples.

The published state is the counter's, except:

- STALE while the estimator warms up (after the first sample, a gap or a sample-rate change):
  the velocity, hence the state, is unknown; when the warm-up ends, the counter is first given
  the velocities the estimator replayed for the warm-up samples (bias known), so an event that
  began during the warm-up is counted from its start;
- a rejected sample (NaN/Inf, time backwards, repeated stamp, saturation) leaves the counter
  where it was; if that is NORMAL the published state is STALE, so bad input never reads NORMAL;
  an event state (FLANGE_CONTACT ... DERAILING) is held, an alarm is never lowered by bad input;
- a restart (gap, large backward jump, rate change) resets estimator and counter. The
  estimator's warm-up takes the rate as the median of 16 intervals, so a jittered stamp cannot
  start a loop of restarts; a rate that contradicts a configured ``sample_rate_hz`` is an ERROR,
  reported once, and the filter is redesigned at the stamps' running rate.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from wheelclimb_diag.lateral_velocity import (
    DEFAULT_CUTOFF_HZ,
    DEFAULT_ORDER,
    DEFAULT_WARMUP_SAMPLES,
    LateralVelocityEstimator,
    as_samples,
)
from wheelclimb_diag.peak_counter import AlarmState, Peak, PeakCounter, PeakCounterSettings
from wheelclimb_diag.sample_checks import ERROR, WARN, SampleVerdict, StreamGuard

IMU_AXES = ("x", "y", "z")
RATE_WINDOW = 16  # intervals of the guard's running rate used to notice a rate change
RATE_TOLERANCE = 0.1  # relative change of the sample rate that forces a new filter design


def imu_lateral_accel_mps2(linear_acceleration, axis: str, sign: float) -> float:
    """Lateral acceleration [m/s^2, REP-103 y, left +] from an Imu's ``linear_acceleration``.

    ``axis`` names the accelerometer axis that is lateral and ``sign`` is +1 when it points to
    the left, -1 when to the right, so a real accelerometer mounted any way round can feed the
    detector.
    """
    if axis not in IMU_AXES:
        raise ValueError(f"Imu axis must be one of {IMU_AXES}, got {axis!r}")
    if sign not in (1.0, -1.0):
        raise ValueError(f"Imu axis sign must be +1 or -1, got {sign}")
    return sign * float(getattr(linear_acceleration, axis))


@dataclass(frozen=True)
class DetectorSettings:
    """Everything a :class:`Detector` needs; defaults for the one-fifth scale rig.

    cutoff_hz, order, warmup_samples, sample_rate_hz: the velocity estimator's (module
    :mod:`~wheelclimb_diag.lateral_velocity`; ``sample_rate_hz=None`` takes it from the stamps).
    bias_mps2: known accelerometer bias [m/s^2], default 0 (a calibrated accelerometer; the
        simulator's chain has none unless asked): the simulator's and the rig node's records
        start at the actuator trigger with the wheelset already moving, so there is no rest to
        learn it from. ``None`` learns it from the first ``warmup_samples``, which must then see
        the wheelset at rest (a real rig's lead-in).
    max_gap_s: longest interval between samples bridged (by linear interpolation of the
        acceleration) without a restart [s]; 12.5 ms is 5 periods at 400 Hz, well inside the
        ~20 ms deceleration of a flange impact, so a bridged gap cannot hide one. Every bridged
        interval is a WARN (``bridged``); a longer one restarts the stream.
    saturation_limit_mps2: accelerometer range [m/s^2]; ``None``: no saturation check.
    counter: the peak counter's thresholds.
    """

    cutoff_hz: float = DEFAULT_CUTOFF_HZ
    order: int = DEFAULT_ORDER
    warmup_samples: int = DEFAULT_WARMUP_SAMPLES
    sample_rate_hz: float | None = None
    bias_mps2: float | None = 0.0
    max_gap_s: float = 0.0125
    saturation_limit_mps2: float | None = None
    counter: PeakCounterSettings = field(default_factory=PeakCounterSettings)


@dataclass(frozen=True)
class DetectorOutput:
    """The outcome of one sample.

    ``state``: published alarm state. ``lateral_velocity_mps``: the estimate, ``None`` when the
    sample gave none (warm-up, rejected). ``verdict``: the guard's. ``reason``: why the state is
    what it is, for people. ``new_peaks``: the peaks confirmed by this sample (several when it
    ends a replayed warm-up), oldest first.
    """

    t_s: float
    state: AlarmState
    lateral_velocity_mps: float | None
    verdict: SampleVerdict
    reason: str
    new_peaks: tuple[Peak, ...]


class Detector:
    """Guard + estimator + counter for one accelerometer stream (module docstring)."""

    def __init__(self, settings: DetectorSettings | None = None) -> None:
        self.settings = settings or DetectorSettings()
        s = self.settings
        self.guard = StreamGuard(s.max_gap_s, s.saturation_limit_mps2, rate_window=RATE_WINDOW)
        self.estimator = LateralVelocityEstimator(
            s.cutoff_hz, s.order, s.warmup_samples, s.sample_rate_hz, s.bias_mps2
        )
        self.counter = PeakCounter(s.counter)
        self.state = AlarmState.STALE
        self.reason = "no input yet"
        self.restarts = 0
        # The stamps' rate once it contradicted a configured sample_rate_hz: kept for restarts.
        self._stamps_rate_hz: float | None = None
        # A stamps' rate the filter cannot take: not tried again while the stamps keep it.
        self._unusable_rate_hz: float | None = None

    def _restart(self) -> None:
        self.restarts += 1
        self.estimator.reset(self._stamps_rate_hz)
        self.counter.reset()

    def _count(self, t_s: float, velocity_mps: float, new_peaks: list[Peak]) -> AlarmState:
        """One velocity into the counter; a peak it confirms is appended to ``new_peaks``."""
        before = self.counter.confirmed
        state = self.counter.update(t_s, velocity_mps)
        if self.counter.confirmed > before:
            new_peaks.append(self.counter.peaks[-1])
        return state

    def step(self, t_s: float, lateral_accel_mps2: float) -> DetectorOutput:
        """Process one sample: stamp [s], lateral acceleration [m/s^2] (REP-103 y, left +)."""
        verdict = self.guard.accept(t_s, (lateral_accel_mps2,))
        if not verdict.ok:
            return self.reject(t_s, verdict)
        if verdict.restart:
            self._restart()
        elif self._rate_changed():
            verdict = self._redesign_at_running_rate()
        was_ready = self.estimator.ready
        try:
            velocity = self.estimator.update(t_s, lateral_accel_mps2)
        except ValueError as error:  # the stamps' rate does not suit the filter settings
            self._restart()
            failed = SampleVerdict(
                ok=False, level=ERROR, issue=f"estimator: {error}", restart=False
            )
            return self.reject(t_s, failed)
        new_peaks: list[Peak] = []
        replayed_t_s, replayed_v = self.estimator.replayed
        if not was_ready and self.estimator.ready and replayed_t_s.size:
            # This sample ended a warm-up that is replayed (bias known): the counter takes the
            # warm-up's velocities, this sample's the last of them.
            for t_replayed, v_replayed in zip(replayed_t_s[:-1], replayed_v[:-1], strict=True):
                self._count(float(t_replayed), float(v_replayed), new_peaks)
            velocity = float(replayed_v[-1])
        if velocity is None:
            reason = (
                f"warming up: bias and sample rate from {self.estimator.warmup_samples} samples"
            )
            if verdict.issue:
                reason = f"{verdict.issue}; {reason}"
            return self._output(t_s, AlarmState.STALE, None, verdict, reason, ())
        state = self._count(t_s, velocity, new_peaks)
        return self._output(t_s, state, velocity, verdict, self.counter.reason, tuple(new_peaks))

    def _redesign_at_running_rate(self) -> SampleVerdict:
        """Restart for a new sample rate: a new warm-up measures it, or, against a configured
        rate, the filter is designed at the guard's running (median) rate."""
        running_hz = self.guard.sample_rate_hz
        issue = (
            f"sample rate changed from {self.estimator.sample_rate_hz:.4g} Hz to "
            f"{running_hz:.4g} Hz"
        )
        level, design_hz = WARN, None
        nominal_hz = self.settings.sample_rate_hz
        if nominal_hz is not None and abs(running_hz / nominal_hz - 1.0) > RATE_TOLERANCE:
            issue = (
                f"stamps give {running_hz:.4g} Hz, sample_rate_hz is {nominal_hz:.4g} Hz: "
                "filtering at the stamps' rate"
            )
            level, design_hz = ERROR, running_hz
        self.restarts += 1
        self.counter.reset()
        try:
            self.estimator.reset(design_hz)
        except ValueError as error:  # the stamps' rate does not suit the filter settings either
            self._stamps_rate_hz, self._unusable_rate_hz = None, running_hz
            self.estimator.reset()
            return SampleVerdict(ok=True, level=ERROR, issue=f"{issue}; {error}", restart=True)
        self._stamps_rate_hz, self._unusable_rate_hz = design_hz, None
        return SampleVerdict(ok=True, level=level, issue=issue, restart=True)

    def _rate_changed(self) -> bool:
        """Whether the running rate left the design rate; checked every RATE_WINDOW samples."""
        design_hz = self.estimator.sample_rate_hz
        if design_hz is None or self.guard.counts["accepted"] % RATE_WINDOW:
            return False
        running_hz = self.guard.sample_rate_hz
        if running_hz is None or self.guard.sample_rate.count < RATE_WINDOW:
            return False
        unusable = self._unusable_rate_hz
        if unusable is not None and abs(running_hz / unusable - 1.0) <= RATE_TOLERANCE:
            return False  # reported already; the configured rate stays in use
        return abs(running_hz / design_hz - 1.0) > RATE_TOLERANCE

    def reject(self, t_s: float, verdict: SampleVerdict) -> DetectorOutput:
        """The output for a sample refused before or by the guard (e.g. a wrong Imu frame)."""
        held = self.counter.state
        if held == AlarmState.NORMAL:
            state, reason = AlarmState.STALE, f"sample rejected ({verdict.issue}): state unknown"
        else:
            state, reason = held, f"{self.counter.reason}; sample rejected ({verdict.issue})"
        if not math.isfinite(t_s):
            last_t_s = self.guard.last_accepted_t_s
            t_s = math.nan if last_t_s is None else last_t_s
        return self._output(t_s, state, None, verdict, reason, ())

    def _output(
        self,
        t_s: float,
        state: AlarmState,
        velocity: float | None,
        verdict: SampleVerdict,
        reason: str,
        new_peaks: tuple[Peak, ...],
    ) -> DetectorOutput:
        self.state, self.reason = state, reason
        return DetectorOutput(t_s, state, velocity, verdict, reason, new_peaks)


@dataclass(frozen=True)
class Transition:
    """A change of the published state at stamp ``t_s`` [s], with its reason."""

    t_s: float
    state: AlarmState
    reason: str


@dataclass(frozen=True)
class DetectionResult:
    """:func:`detect` over a recording: per-sample states and velocities, peaks, transitions."""

    t_s: np.ndarray
    states: np.ndarray  # AlarmState values, one per sample
    lateral_velocity_mps: np.ndarray  # NaN where the sample gave no estimate
    peaks: list[Peak]
    transitions: list[Transition]
    issue_counts: dict[str, int]

    @property
    def final_state(self) -> AlarmState:
        """The state after the last sample (STALE for an empty recording)."""
        return AlarmState(int(self.states[-1])) if self.states.size else AlarmState.STALE

    @property
    def classification(self) -> str:
        """The run's outcome as the alarm sees it (:func:`classify`)."""
        return classify(self.transitions)


def classify(transitions: list[Transition]) -> str:
    """``"complete"``, ``"marginal"`` or ``"nonderailment"`` from a run's alarm transitions.

    Complete: the last state other than STALE is CLIMBING or DERAILING (the wheel was still
    climbing when the recording ended). Marginal: otherwise, a MARGINAL alarm was raised.
    Nonderailment: neither.
    """
    settled = [tr.state for tr in transitions if tr.state != AlarmState.STALE]
    if settled and settled[-1] in (AlarmState.CLIMBING, AlarmState.DERAILING):
        return "complete"
    if AlarmState.MARGINAL in settled:
        return "marginal"
    return "nonderailment"


def detect(
    t_s: np.ndarray, lateral_accel_mps2: np.ndarray, settings: DetectorSettings | None = None
) -> DetectionResult:
    """Run a fresh :class:`Detector` over a whole recording, sample by sample."""
    stamps, accel = as_samples(t_s, lateral_accel_mps2)
    detector = Detector(settings)
    states = np.empty(stamps.size, dtype=np.uint8)
    velocity = np.full(stamps.size, np.nan)
    peaks: list[Peak] = []
    transitions: list[Transition] = []
    previous = None
    for i, (t, a) in enumerate(zip(stamps.tolist(), accel.tolist(), strict=True)):
        out = detector.step(t, a)
        states[i] = out.state
        if out.lateral_velocity_mps is not None:
            velocity[i] = out.lateral_velocity_mps
        peaks.extend(out.new_peaks)
        if out.state != previous:
            transitions.append(Transition(out.t_s, out.state, out.reason))
            previous = out.state
    return DetectionResult(
        stamps, states, velocity, peaks, transitions, dict(detector.guard.counts)
    )
