"""The campaign's live fail-safe watch during a run (no ROS: fed messages and monotonic time).

It says stop, at once, when:

- any node's /diagnostics status is ERROR (also between runs: the next one is not started);
- the alarm is CLIMBING or DERAILING (stop at once; the rule of :mod:`~wheelclimb_campaign.rules`);
- the alarm, or the diagnostics or criteria node's status, goes STALE after it was live in this
  run, and the run's result does not follow within ``end_grace_s`` (the samples stop at a run's
  normal end too: the diagnostics node's STALE comes ``stale_timeout_s`` = 0.5 s after the last
  sample, the rig's result just before it);
- the train side is no longer there (:mod:`~wheelclimb_campaign.liveness`: a node's heartbeat
  overdue, rig_node gone from the graph, the rig's samples stopping mid-run), also between runs:
  nothing then would tell STALE.
"""

from __future__ import annotations

from dataclasses import dataclass

from wheelclimb_diag.peak_counter import AlarmState

from wheelclimb_campaign.liveness import DIAGNOSTICS_STATUS, Liveness
from wheelclimb_campaign.rules import CONTINUE, DERAILING, Decision, fail_safe

CRITERIA_STATUS = "criteria_node: pulse scoring"
WATCHED_FOR_STALE = (DIAGNOSTICS_STATUS, CRITERIA_STATUS)
OK, WARN, ERROR, STALE = 0, 1, 2, 3  # diagnostic_msgs/DiagnosticStatus levels


@dataclass
class WatchSettings:
    """``end_grace_s``: how long after a STALE the run's result may still come [s]."""

    end_grace_s: float = 0.5

    def __post_init__(self) -> None:
        if not (0.0 < self.end_grace_s < 1.0):
            raise ValueError(f"end_grace_s must be in (0, 1) s, got {self.end_grace_s}")


class LiveWatch:
    """Feed it what arrives (:meth:`alarm`, :meth:`status`, and ``liveness``'s graph and
    samples); ask :meth:`check` often."""

    def __init__(
        self, settings: WatchSettings | None = None, liveness: Liveness | None = None
    ) -> None:
        self.settings = settings or WatchSettings()
        self.liveness = liveness or Liveness()
        self.failure: Decision | None = None  # sticky: once stopped, always stopped
        self.trigger_s: float | None = None  # when the event that stopped it arrived
        self._in_run = False
        self._live: set[str] = set()  # sources live (not STALE) since the run started
        self._stale_since_s: float | None = None
        self._stale_what = ""

    def start_run(self, now_s: float) -> Decision | None:
        """A run is about to start: the failure that forbids it, if any."""
        missing = self.liveness.lost(now_s) or self.liveness.missing(now_s)
        if self.failure is None and missing is not None:
            self.fail(fail_safe(f"{missing}: the run cannot be seen"), now_s)
        if self.failure is not None:
            return self.failure
        self._in_run, self._live, self._stale_since_s = True, set(), None
        return None

    def run_ended(self) -> None:
        """The run's result came: the silence that follows is its normal end."""
        self._in_run, self._stale_since_s = False, None
        self.liveness.run_ended()

    def alarm(self, state: AlarmState, now_s: float) -> Decision | None:
        if not self._in_run:
            return self.failure
        if state in (AlarmState.CLIMBING, AlarmState.DERAILING):
            return self.fail(Decision(DERAILING, f"{state.name}: wheel climbing, stopped at once"),
                              now_s)  # fmt: skip
        self._note("alarm", state == AlarmState.STALE, now_s)
        return self.failure

    def status(self, name: str, level: int, message: str, now_s: float) -> Decision | None:
        self.liveness.heartbeat(name, message, now_s)
        if level == ERROR:
            return self.fail(fail_safe(f"{name} reports ERROR: {message}"), now_s)
        if self._in_run and name in WATCHED_FOR_STALE:
            self._note(name, level == STALE, now_s)
        return self.failure

    def check(self, now_s: float) -> Decision | None:
        """The failure due by ``now_s`` (the train side lost, STALE without the run's end), if
        any."""
        if self.failure is not None:
            return self.failure
        lost = self.liveness.lost(now_s)
        if lost is not None:
            return self.fail(fail_safe(lost), now_s)
        grace = self.settings.end_grace_s
        if self._in_run and self._stale_since_s is not None and now_s - self._stale_since_s > grace:
            return self.fail(fail_safe(f"{self._stale_what} went STALE during the run"),
                              self._stale_since_s)  # fmt: skip
        return None

    def _note(self, source: str, stale: bool, now_s: float) -> None:
        if not stale:
            self._live.add(source)
        elif source in self._live and self._stale_since_s is None:
            self._stale_since_s, self._stale_what = now_s, source

    def fail(self, decision: Decision, now_s: float) -> Decision:
        """Stop for ``decision`` (the first failure stays), triggered at ``now_s``."""
        if self.failure is None and decision.kind != CONTINUE:
            self.failure, self.trigger_s = decision, now_s
        return self.failure
