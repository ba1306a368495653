"""What a campaign collects about one run, as plain data (no ROS): alarms, pulse scores, the
lateral velocity, and the run's end as the rig (or the operator) reports it.

Runs are told apart by stamps, never by run ids in the streams: a run's evidence is what is
stamped from its first to its last sample (:class:`RunWindow`), the stamps the rig's StartRun
response gives (on a train: the first and last accelerometer samples between the operator's
start and end).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

from wheelclimb_diag.peak_counter import AlarmState
from wheelclimb_sim.rig.messages import stamp_ns


@dataclass(frozen=True)
class RunWindow:
    """A run's first and last sample stamps [ns]; empty when no sample was published."""

    first_ns: int
    last_ns: int

    @classmethod
    def of(cls, reply) -> RunWindow:
        """The window a StartRun response names (empty when it published no sample)."""
        if not reply.samples_published:
            return cls(1, 0)
        return cls(stamp_ns(reply.first_sample_stamp), stamp_ns(reply.last_sample_stamp))

    def holds(self, stamp_ns: int) -> bool:
        return self.first_ns <= stamp_ns <= self.last_ns

    @property
    def empty(self) -> bool:
        return self.last_ns < self.first_ns


@dataclass(frozen=True)
class AlarmSeen:
    """One DerailmentAlarm: header stamp [ns], state, peaks (REP-103 y velocities [m/s] and
    their stamps [s]), reason."""

    stamp_ns: int
    state: AlarmState
    peak_lateral_velocity_mps: tuple[float, ...] = ()
    peak_times_s: tuple[float, ...] = ()
    reason: str = ""


@dataclass(frozen=True)
class PulseSeen:
    """One PulseScore: end stamp [ns], signal, PEAK, TAT [s], JNR t1 [s], criterion -> pass."""

    stamp_ns: int
    signal: str
    peak: float
    tat_s: float
    t_jnr_s: float
    verdicts: dict[str, bool] = field(default_factory=dict)


@dataclass(frozen=True)
class RunEnd:
    """How a run ended, as its source reports it (the rig's StartRun response).

    ``truth`` is the simulator's outcome (``None`` on a train); ``truth_run_ids`` the run ids the
    rig's WheelsetState messages carried within the run's window (truth; the campaign checks them
    against the id it asked for, the nodes never read them).
    """

    run_id: str
    success: bool
    message: str
    window: RunWindow
    samples: int
    truth: str | None = None
    max_flange_climb_m: float | None = None
    peak_wheel_lv: float | None = None
    truth_run_ids: frozenset[str] = frozenset()


def in_window(items, window: RunWindow) -> list:
    """The items (with ``stamp_ns``) stamped within the run."""
    return [item for item in items if window.holds(item.stamp_ns)]


def run_alarms(alarms: list[AlarmSeen], window: RunWindow) -> list[AlarmSeen]:
    """The run's alarms: those stamped within it, after the state it started in.

    The alarm is published on change only, so on one continuous stream (a train: no gap, the
    detector never restarts) a quiet run has none of its own: unless one is stamped at the
    run's first sample, the last alarm received before the run is its starting state,
    restamped there. Peaks stamped before the run are dropped from every alarm (the state
    says what they did).
    """
    own = in_window(alarms, window)
    if not own or own[0].stamp_ns != window.first_ns:
        before = [a for a in alarms if a.stamp_ns < window.first_ns]
        if before:
            own.insert(0, dataclasses.replace(before[-1], stamp_ns=window.first_ns))
    first_s = window.first_ns * 1e-9 - 1e-9
    return [_peaks_from(alarm, first_s) for alarm in own]


def _peaks_from(alarm: AlarmSeen, first_s: float) -> AlarmSeen:
    keep = [i for i, t in enumerate(alarm.peak_times_s) if t >= first_s]
    if len(keep) == len(alarm.peak_times_s):
        return alarm
    return dataclasses.replace(
        alarm,
        peak_lateral_velocity_mps=tuple(alarm.peak_lateral_velocity_mps[i] for i in keep),
        peak_times_s=tuple(alarm.peak_times_s[i] for i in keep),
    )


def diagnosed_through(window: RunWindow, last_velocity_ns: int | None) -> bool:
    """Whether the diagnostics node had caught up with the run: its lateral velocity (one per
    sample, published before that sample's alarm) reached the run's last sample stamp."""
    return last_velocity_ns is not None and last_velocity_ns >= window.last_ns


def state_sequence(alarms: list[AlarmSeen]) -> list[AlarmState]:
    """The alarm states in the order published, repeats dropped."""
    states: list[AlarmState] = []
    for alarm in alarms:
        if not states or states[-1] != alarm.state:
            states.append(alarm.state)
    return states
