"""Is the train side there? Fed heartbeats, looks at the ROS graph and sample arrivals (no ROS).

The campaign sees the train through what reaches it: the periodic /diagnostics status of the
diagnostics node (and of the rig), the ROS graph (the start_run service's server, the publishers
of the Imu and the alarm), and during a run the rig's samples. :meth:`Liveness.missing` names
what a run cannot start without; :meth:`Liveness.lost` what has gone since the campaign got under
way (:meth:`Liveness.arm`), in a run or between runs. A DDS participant that dies without saying
so (SIGKILL, a link down) stays in the graph until its lease runs out (Fast DDS: 20 s), so the
heartbeats and the samples are what notice those; the graph notices a node that shut down.
"""

from __future__ import annotations

from dataclasses import dataclass

DIAGNOSTICS_STATUS = "wheelclimb_diag: lateral velocity alarm"
RIG_STATUS = "wheelclimb rig"
RIG_BUSY_PREFIX = "running "  # the rig's status message during a run: "running <run id>"
HEARTBEAT_NAMES = {DIAGNOSTICS_STATUS: "diagnostics_node", RIG_STATUS: "rig_node"}
START_RUN_SERVICE = "/wheelclimb/start_run"
#: Asked just before each StartRun: an answer proves the link to the rig is up now (a heartbeat
#: only proves it was up within heartbeat_timeout_s).
RIG_PING_SERVICE = "/rig_node/get_parameters"


@dataclass(frozen=True)
class LivenessSettings:
    """``heartbeat_timeout_s``: longest silence of a watched node's /diagnostics status (sent
    every 1 s); ``sample_timeout_s``: longest gap between the rig's samples within a run (400 Hz;
    a run's samples stop just before its result); ``first_sample_timeout_s``: longest wait from
    StartRun to the run's first sample (the rig simulates the run first). All wall time [s]."""

    heartbeat_timeout_s: float = 2.0
    sample_timeout_s: float = 0.75
    first_sample_timeout_s: float = 5.0

    def __post_init__(self) -> None:
        for name in ("heartbeat_timeout_s", "sample_timeout_s", "first_sample_timeout_s"):
            if not getattr(self, name) > 0.0:
                raise ValueError(f"{name} must be > 0 s, got {getattr(self, name)}")


@dataclass(frozen=True)
class GraphView:
    """One look at the ROS graph: is start_run served, how many publish the Imu and the alarm."""

    start_run_served: bool
    imu_publishers: int
    alarm_publishers: int


class Liveness:
    """What the campaign has heard from the train, and when (monotonic wall time [s]).

    ``rig``: a rig_node is expected (its heartbeat, start_run, the Imu publisher); False in
    operator mode, where only the diagnostics node is watched.
    """

    def __init__(self, settings: LivenessSettings | None = None, rig: bool = True) -> None:
        self.settings = settings or LivenessSettings()
        self.rig = rig
        self.heard_s: dict[str, float] = {}
        self.rig_busy_with = ""  # the run the rig's last status says it is publishing
        self.graph_view: GraphView | None = None
        self._seen = GraphView(False, 0, 0)  # what the graph has held at least once
        self._armed = False
        self._run_started_s: float | None = None  # a StartRun run under way since then
        self._last_sample_s: float | None = None

    @property
    def watched(self) -> tuple[str, ...]:
        """The statuses whose silence counts."""
        return (DIAGNOSTICS_STATUS, RIG_STATUS) if self.rig else (DIAGNOSTICS_STATUS,)

    def heartbeat(self, name: str, message: str, now_s: float) -> None:
        """A /diagnostics status named ``name`` arrived."""
        if name in HEARTBEAT_NAMES:
            self.heard_s[name] = now_s
        if name == RIG_STATUS:
            busy = message.startswith(RIG_BUSY_PREFIX)
            self.rig_busy_with = message.removeprefix(RIG_BUSY_PREFIX) if busy else ""

    def graph(self, view: GraphView) -> None:
        """The graph as it is now."""
        self.graph_view = view
        seen = self._seen
        self._seen = GraphView(
            seen.start_run_served or view.start_run_served,
            max(seen.imu_publishers, view.imu_publishers),
            max(seen.alarm_publishers, view.alarm_publishers),
        )

    def sample(self, now_s: float) -> None:
        """One of the rig's samples arrived."""
        self._last_sample_s = now_s

    def arm(self) -> None:
        """The campaign is under way: from now on :meth:`lost` applies."""
        self._armed = True

    def run_started(self, now_s: float) -> None:
        """A run was asked of the rig (StartRun): its samples are due."""
        self._run_started_s, self._last_sample_s = now_s, None

    def run_ended(self) -> None:
        """The run's result came: its samples stopped as they should."""
        self._run_started_s = None

    def missing(self, now_s: float, busy_counts: bool = False) -> str | None:
        """What a run cannot start without, None when nothing is missing. ``busy_counts``: a
        rig publishing a run (not this campaign's: at start-up) counts as missing."""
        view = self.graph_view
        if self.rig and (view is None or not view.start_run_served):
            return f"no {START_RUN_SERVICE} service (is rig_node running?)"
        for name in self.watched:
            silent = self._silence(name, now_s)
            if silent is not None:
                return silent
        if self.rig and busy_counts and self.rig_busy_with:
            return f"rig_node busy with run {self.rig_busy_with!r}"
        return None

    def lost(self, now_s: float) -> str | None:
        """What has gone since :meth:`arm` (in a run or between runs), None when all is there."""
        if not self._armed:
            return None
        for name in self.watched:
            silent = self._silence(name, now_s)
            if silent is not None:
                return silent
        view, seen = self.graph_view, self._seen
        if view is not None:
            if self.rig and seen.start_run_served and not view.start_run_served:
                return f"rig_node gone: {START_RUN_SERVICE} has no server"
            if self.rig and seen.imu_publishers and not view.imu_publishers:
                return "rig_node gone: /wheelclimb/imu has no publisher"
            if seen.alarm_publishers and not view.alarm_publishers:
                return "diagnostics_node gone: /wheelclimb/alarm has no publisher"
        return self._samples_lost(now_s)

    def _silence(self, name: str, now_s: float) -> str | None:
        who = HEARTBEAT_NAMES[name]
        heard = self.heard_s.get(name)
        if heard is None:
            return f"no status from {who} (its /diagnostics)"
        if now_s - heard > self.settings.heartbeat_timeout_s:
            return f"{who} silent for {now_s - heard:.2f} s (no /diagnostics status)"
        return None

    def _samples_lost(self, now_s: float) -> str | None:
        started, last, s = self._run_started_s, self._last_sample_s, self.settings
        if started is None:
            return None
        if last is None:
            if now_s - started > s.first_sample_timeout_s:
                return f"no sample from the rig {now_s - started:.2f} s after StartRun"
            return None
        if now_s - last > s.sample_timeout_s:
            gap = now_s - last
            return f"the rig's samples stopped {gap:.2f} s ago, no result (link or rig lost)"
        return None
