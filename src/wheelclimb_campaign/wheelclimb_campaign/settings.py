"""A campaign's settings (SI inside; mm and deg only at the CLI's edge) and its run requests."""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass


@dataclass(frozen=True)
class CampaignSettings:
    """The speeds to step through and the run every speed repeats (report 4.6).

    ``track_misalignment_m`` is the amplitude of the perturbed track section, signed REP-103
    (negative: toward the right rail, the climbing one of the report's tests); ``yaw_rad`` the
    report's angle of attack. ``force_n``/``hold_s``: an optional lateral force pulse toward the
    climbing rail. ``result_margin_s``: wall time a run's result may take beyond its simulated
    duration before it counts as late; ``settle_s``: wait after a run's result for its last
    alarms and pulse scores (the criteria node scores a pulse still open 0.5 s after the input
    stops); ``wait_s``: longest wait at the start for the train side (start_run, the nodes'
    statuses), then the campaign gives up.
    """

    speeds_mps: tuple[float, ...]
    params: str = "scale_rig"
    yaw_rad: float = 0.0
    track_misalignment_m: float = 0.0
    track_misalignment_length_m: float = 1.0
    force_n: float = 0.0
    hold_s: float = 0.1
    duration_s: float = 1.0
    process: str = "B"
    result_margin_s: float = 60.0
    settle_s: float = 1.0
    wait_s: float = 4.0
    label: str = ""

    def __post_init__(self) -> None:
        if not self.speeds_mps:
            raise ValueError("a campaign needs at least one speed")
        for name, value in asdict(self).items():
            if isinstance(value, float) and not math.isfinite(value):
                raise ValueError(f"{name} must be finite, got {value}")
        if any(not math.isfinite(v) or v <= 0.0 for v in self.speeds_mps):
            raise ValueError(f"speeds must be finite and > 0 m/s, got {list(self.speeds_mps)}")
        if any(b <= a for a, b in zip(self.speeds_mps, self.speeds_mps[1:], strict=False)):
            raise ValueError(f"speeds must rise from run to run, got {list(self.speeds_mps)}")
        if self.track_misalignment_m and self.track_misalignment_length_m <= 0.0:
            raise ValueError("a perturbed section needs a length > 0 m")
        if self.force_n < 0.0 or self.hold_s < 0.0 or self.duration_s <= 0.0:
            raise ValueError("force, hold must be >= 0 and the duration > 0")
        if self.process not in ("B", "C"):
            raise ValueError(f"process must be B or C, got {self.process!r}")
        if self.result_margin_s <= 0.0 or self.settle_s < 0.6 or self.wait_s <= 0.0:
            raise ValueError("result_margin_s and wait_s must be > 0 and settle_s >= 0.6 s")

    def start_run_fields(self, speed_mps: float, run_id: str) -> dict:
        """The StartRun request's fields for one run (wheelclimb_msgs/srv/StartRun)."""
        return {
            "parameter_set": self.params,
            "run_id": run_id,
            "process": self.process,
            "forward_speed_mps": float(speed_mps),
            "yaw_angle_of_attack_rad": float(self.yaw_rad),
            "input_shape": 0,  # INPUT_PULSE
            "force_amplitude_n": float(self.force_n),
            "force_hold_s": float(self.hold_s),
            "track_misalignment_m": float(self.track_misalignment_m),
            "track_misalignment_length_m": float(self.track_misalignment_length_m),
            "duration_s": float(self.duration_s),
        }

    def describe(self) -> str:
        """One line for people."""
        parts = [f"{self.params}", f"yaw {math.degrees(self.yaw_rad):g} deg"]
        if self.track_misalignment_m:
            parts.append(
                f"misalignment {self.track_misalignment_m * 1e3:g} mm over "
                f"{self.track_misalignment_length_m:g} m"
            )
        if self.force_n:
            parts.append(f"force {self.force_n:g} N held {self.hold_s:g} s")
        speeds = " ".join(f"{v:g}" for v in self.speeds_mps)
        return ", ".join(parts) + f"; speeds {speeds} m/s"
