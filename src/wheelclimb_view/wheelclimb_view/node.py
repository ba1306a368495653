"""``live_view``: the diagnostics live in Foxglove, through the foxglove-sdk WebSocket server.

Wiring only; the channel table, schemas and log times are :mod:`wheelclimb_view.channels`, the
derived channels :mod:`wheelclimb_view.derived`.

Subscribes (raw: the serialized bytes are passed through to Foxglove, never re-encoded) to every
topic of :data:`~wheelclimb_view.channels.BRIDGED` and logs each message on a Foxglove channel of
the same name (schema encoding ``ros2msg``, message encoding ``cdr``), at its header stamp or,
for a topic without one of the samples' time, at the latest sample stamp seen (this node's clock
before any). Derived JSON channels (``/wheelclimb/view/...``): each counted peak at its stamp,
the peak counter's rest band, the climbing wheel's L/V with the latest quasisteady limit scored,
the campaign's speed, run and decision. A message the view cannot derive from is logged
(throttled) and skipped; the climbing L/V is derived only while a Foxglove client subscribes.

Parameters: :data:`PARAMETERS` (``live_view --help``).
"""

from __future__ import annotations

import sys

import foxglove
import rclpy
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
from rclpy.serialization import deserialize_message
from std_msgs.msg import String
from wheelclimb_bag.ros.types import message_class
from wheelclimb_diag.peak_counter import PeakCounterSettings
from wheelclimb_sim.node_parameters import ParameterSpec, declare_parameters, exit_if_help

from wheelclimb_msgs.msg import DerailmentAlarm, PulseScore, WheelRailForces
from wheelclimb_view import derived
from wheelclimb_view.channels import BRIDGED, CDR, ROS2MSG, Bridged, TimeBase, schema_text

DEPTH = 1000  # a view that stalls briefly catches up (2.5 s at 400 Hz)
DEFAULT_PORT = 8765
MAX_PORT = 65535
#: Messages queued per WebSocket client; a client slower than the stream for longer loses the
#: oldest (the SDK's rule). ~3 s of the bridged and derived streams at the rig's 400 Hz.
DEFAULT_BACKLOG = 4096
DESCRIPTION = "The wheelclimb diagnostics live in Foxglove (a foxglove-sdk WebSocket server)."
_COUNTER = PeakCounterSettings()
PARAMETERS = (
    ParameterSpec("host", "127.0.0.1", "address to serve on (default: only this machine's "
                  "Foxglove can connect)"),
    ParameterSpec("port", DEFAULT_PORT, "WebSocket port (Foxglove's default; 0: any free one, "
                  "logged)"),
    ParameterSpec("rest_fraction", _COUNTER.rest_fraction, "the peak counter's, for the rest "
                  "band (PeakCounterSettings)"),
    ParameterSpec("rest_min_mps", _COUNTER.rest_min_mps, "the peak counter's narrowest rest "
                  "band [m/s]"),
    ParameterSpec("min_peak_mps", _COUNTER.min_peak_mps, "the peak counter's event threshold "
                  "[m/s]"),
    ParameterSpec("rest_band_period_s", 0.05, "how often the rest band is drawn (wall clock) "
                  "[s]"),
    ParameterSpec("client_backlog", DEFAULT_BACKLOG, "messages queued per Foxglove client; one "
                  "further behind loses the oldest"),
)  # fmt: skip


def subscription_qos(channel: Bridged) -> QoSProfile:
    """Reliable (and transient local when latched), or best effort for a sample stream."""
    return QoSProfile(
        depth=DEPTH,
        reliability=ReliabilityPolicy.BEST_EFFORT
        if channel.best_effort
        else ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.TRANSIENT_LOCAL
        if channel.latched
        else DurabilityPolicy.VOLATILE,
    )


class LiveViewNode(Node):
    """A foxglove-sdk WebSocket server and the subscriptions that feed it."""

    def __init__(self) -> None:
        super().__init__("live_view")
        values = declare_parameters(self, PARAMETERS)
        host, port = values["host"], values["port"]
        self.rest_settings = PeakCounterSettings(
            rest_fraction=values["rest_fraction"],
            rest_min_mps=values["rest_min_mps"],
            min_peak_mps=values["min_peak_mps"],
        )
        period_s, backlog = values["rest_band_period_s"], values["client_backlog"]
        if backlog < 1:
            raise ValueError(f"client_backlog must be >= 1, got {backlog}")
        if not period_s > 0.0:
            raise ValueError(f"rest_band_period_s must be > 0, got {period_s}")
        if not 0 <= port <= MAX_PORT:
            raise ValueError(f"port must be 0 (any free one) to {MAX_PORT}, got {port}")
        self.foxglove_context = foxglove.Context()
        try:
            self.server = foxglove.start_server(
                name="wheelclimb live view",
                host=host,
                port=port,
                context=self.foxglove_context,
                message_backlog_size=backlog,
            )
        except RuntimeError as error:  # foxglove's FoxgloveError: the address or port
            raise ValueError(f"cannot serve on ws://{host}:{port}: {error}") from None
        self.get_logger().info(f"Foxglove WebSocket server on ws://{host}:{self.server.port}")
        self.times = TimeBase(lambda: self.get_clock().now().nanoseconds)
        self.derived = {
            topic: foxglove.Channel(topic, schema=schema, context=self.foxglove_context)
            for topic, schema in derived.SCHEMAS.items()
        }
        self.channels = {}
        for channel in BRIDGED:
            schema = foxglove.Schema(
                name=channel.msgtype, encoding=ROS2MSG, data=schema_text(channel.msgtype).encode()
            )
            self.channels[channel.topic] = foxglove.Channel(
                channel.topic, schema=schema, message_encoding=CDR, context=self.foxglove_context
            )
            self.create_subscription(
                message_class(channel.msgtype),
                channel.topic,
                self._bridge(channel),
                subscription_qos(channel),
                raw=True,
            )
        self.peaks = derived.PeakMarkers()
        self.campaign = derived.CampaignTrack()
        self.band = derived.rest_band((), self.rest_settings)
        self.quasisteady_limit: float | None = None
        # On the wall clock: a sim-time clock without /clock (a bag played without --clock)
        # never fires; the band is logged at the latest sample stamp all the same.
        self.create_timer(
            period_s, self._draw_rest_band, clock=Clock(clock_type=ClockType.STEADY_TIME)
        )

    def _bridge(self, channel: Bridged):
        foxglove_channel = self.channels[channel.topic]
        follow, wanted = {
            "/wheelclimb/alarm": (self._on_alarm, None),
            # 400 Hz: deserialized and encoded only while a client watches the climbing L/V
            "/wheelclimb/wheel_forces": (
                self._on_forces, self.derived[derived.CLIMBING_LV_TOPIC].has_sinks),
            "/wheelclimb/pulse_scores": (self._on_pulse, None),
            "/wheelclimb/campaign/status": (self._on_campaign, None),
        }.get(channel.topic, (None, None))  # fmt: skip
        logger = self.get_logger()
        if follow is not None:
            follow = derived.guarded(
                follow,
                lambda why: logger.error(f"{channel.topic}: {why}", throttle_duration_sec=5.0),
            )

        def receive(raw: bytes) -> None:
            log_time, warning = self.times.log_time(channel, raw)
            if warning is not None:
                logger.warning(warning)
            foxglove_channel.log(raw, log_time=log_time)
            if follow is not None and (wanted is None or wanted()):
                follow(raw, log_time)

        return receive

    def _on_alarm(self, raw: bytes, log_time: int) -> None:
        alarm = deserialize_message(raw, DerailmentAlarm)
        velocities = list(alarm.peak_lateral_velocity_mps)
        for t_ns, marker in self.peaks.update(list(alarm.peak_times_s), velocities):
            self.derived[derived.PEAKS_TOPIC].log(derived.encode(marker), log_time=t_ns)
        if alarm.state != DerailmentAlarm.STALE:
            self.band = derived.rest_band(velocities, self.rest_settings)
            self._draw_rest_band()

    def _on_forces(self, raw: bytes, log_time: int) -> None:
        forces = deserialize_message(raw, WheelRailForces)
        view = derived.climbing_lv(
            forces.left_lv, forces.right_lv, forces.climbing_wheel, self.quasisteady_limit
        )
        self.derived[derived.CLIMBING_LV_TOPIC].log(derived.encode(view), log_time=log_time)

    def _on_pulse(self, raw: bytes, _log_time: int) -> None:
        self.quasisteady_limit = deserialize_message(raw, PulseScore).quasisteady_limit

    def _on_campaign(self, raw: bytes, log_time: int) -> None:
        try:
            view = self.campaign.update(deserialize_message(raw, String).data)
        except ValueError as error:
            self.get_logger().warning(f"campaign status: {error}")
            return
        self.derived[derived.CAMPAIGN_TOPIC].log(derived.encode(view), log_time=log_time)

    def _draw_rest_band(self) -> None:
        self.derived[derived.REST_BAND_TOPIC].log(
            derived.encode(self.band), log_time=self.times.latest()
        )

    def destroy_node(self) -> None:
        self.server.stop()
        super().destroy_node()


def main(args=None) -> int:
    """Serve until Ctrl-C; 2 with a one-line error for a host or port it cannot serve on;
    ``--help``: the parameters, and exit."""
    from wheelclimb_sim.spin import spin_node

    exit_if_help(args, "live_view", DESCRIPTION, PARAMETERS)
    try:
        return spin_node(LiveViewNode, args)
    except ValueError as error:
        print(f"live_view: error: {error}", file=sys.stderr)
        rclpy.try_shutdown()
        return 2


if __name__ == "__main__":
    raise SystemExit(main())
