"""``bag_player``: a bag published at its recorded timing (ROS 2 wiring of
:class:`~wheelclimb_bag.reading.playback.Player`), as ``ros2 bag play`` does.

Parameters (every option of ``wheelclimb-bag play``, read at start): ``bag`` (path), ``rate``,
``loop``, ``start_offset`` [s], ``delay`` [s], ``start_paused``, ``playback_duration`` [s, 0: to
the end], ``topics`` (names or regular expressions; empty: all), ``exclude`` (regular
expression), ``remap`` (``from:=to`` strings), ``clock`` [Hz, 0: no /clock],
``qos_profile_overrides_path``, ``read_ahead_queue_size``, ``wait_for_subscribers`` (per topic,
0: publish at once), ``wait_for_subscribers_timeout`` [s], ``progress`` (the terminal line).

Each topic gets a publisher of its recorded type with its recorded QoS; the serialized messages
are published as they are (no deserialization). With ``clock`` > 0, ``/clock``
(rosgraph_msgs/Clock, bag time) is published at that rate, for ``use_sim_time`` nodes.
Services, as rosbag2's player has them: ``~/pause``, ``~/resume``, ``~/toggle_paused``,
``~/play_next`` (std_srvs/Trigger), ``~/seek`` (wheelclimb_msgs/Seek), ``~/set_rate``
(wheelclimb_msgs/SetRate). The node exits when playback ends (never with ``loop``).
"""

from __future__ import annotations

import sys
import threading
import time

import rclpy
from rcl_interfaces.msg import ParameterDescriptor
from rclpy.node import Node
from rosgraph_msgs.msg import Clock
from std_srvs.srv import Trigger
from wheelclimb_sim.matching import matched_counts, wait_matched_and_held

from wheelclimb_bag.reading.playback import (
    NS,
    Player,
    PlayOptions,
    expected_subscribers,
    play_topics,
    reached_line,
    waiting_line,
)
from wheelclimb_bag.reading.source import BagSource
from wheelclimb_bag.ros.types import message_class, rclpy_qos
from wheelclimb_msgs.srv import Seek, SetRate

#: parameter -> (PlayOptions field, description)
PARAMETERS = {
    "rate": ("rate", "playback rate (> 0; 1: real time)"),
    "loop": ("loop", "play again from the start at the end"),
    "start_offset": ("start_offset_s", "start this far into the bag [s]"),
    "delay": ("delay_s", "wait this long before playing [s]"),
    "start_paused": ("start_paused", "start paused (resume or play_next to go on)"),
    "playback_duration": ("playback_duration_s", "play only this much bag time [s]; 0: all"),
    "topics": ("topics", "topics to play (names or regular expressions); empty: all"),
    "exclude": ("exclude", "regular expression of topics not to play"),
    "remap": ("remap", "topic remappings FROM:=TO"),
    "clock": ("clock_hz", "publish /clock from bag time at this rate [Hz]; 0: not"),
    "qos_profile_overrides_path": ("qos_profile_overrides_path", "YAML of QoS overrides"),
    "read_ahead_queue_size": ("read_ahead_queue_size", "messages read ahead of playback"),
    "wait_for_subscribers": (
        "wait_for_subscribers",
        "subscribers to wait for on each topic with a known consumer (else on each); 0: none",
    ),
    "wait_for_subscribers_timeout": (
        "wait_for_subscribers_timeout_s",
        "longest wait for those subscribers before playing anyway [s]",
    ),
}


def parameter_value(name: str, value: object, default: object) -> object:
    """A parameter's value as the option's type: an integer for a float (``rate:=5``), one
    string for a list of them (``topics:=/a``); ValueError naming it otherwise."""
    if isinstance(default, tuple):
        items = [value] if isinstance(value, str) else value
        if not (isinstance(items, list) and all(isinstance(v, str) for v in items)):
            raise ValueError(f"parameter {name} must be a list of strings, got {value!r}")
        return tuple(v for v in items if v)
    if isinstance(default, float) and isinstance(value, int) and not isinstance(value, bool):
        return float(value)
    if type(value) is not type(default):
        raise ValueError(f"parameter {name} must be a {type(default).__name__}, got {value!r}")
    return value


class BagPlayerNode(Node):
    """Publishers, /clock, services and the progress line around one Player."""

    def __init__(
        self, bag: str = "", options: PlayOptions | None = None, start: bool = True
    ) -> None:
        """``start`` false: playback begins with :meth:`start_playback`."""
        super().__init__("bag_player")
        defaults = options or PlayOptions()
        bag = self.declare_parameter("bag", bag, ParameterDescriptor(description="bag path")).value
        values = {}
        for name, (attribute, description) in PARAMETERS.items():
            default = getattr(defaults, attribute)
            descriptor = ParameterDescriptor(
                description=description, read_only=True, dynamic_typing=True
            )
            declared = (list(default) or [""]) if isinstance(default, tuple) else default
            value = self.declare_parameter(name, declared, descriptor).value
            values[attribute] = parameter_value(name, value, default)
        progress = self.declare_parameter("progress", sys.stderr.isatty()).value
        if not bag:
            raise ValueError("no bag given (parameter bag)")
        self.options = PlayOptions(**values)
        self.source = BagSource(bag)
        topics = play_topics(self.source, self.options)
        classes = [message_class(t.msgtype) for t in topics]  # all checked before publishing
        self._publishers = [
            self.create_publisher(cls, t.name, rclpy_qos(t.qos))
            for cls, t in zip(classes, topics, strict=True)
        ]
        self.player = Player(self.source, topics, self.options, self._publish)
        if self.options.clock_hz > 0:
            self._clock_publisher = self.create_publisher(Clock, "/clock", 10)
            self.create_timer(1.0 / self.options.clock_hz, self._publish_clock)
        for name, handler in (
            ("pause", self.player.pause),
            ("resume", self._operated("~/resume", self.player.resume)),
            ("toggle_paused", self._operated("~/toggle_paused", self.player.toggle_paused)),
        ):
            self.create_service(Trigger, f"~/{name}", self._trigger(handler))
        self.create_service(Trigger, "~/play_next", self._on_play_next)
        self.create_service(Seek, "~/seek", self._on_seek)
        self.create_service(SetRate, "~/set_rate", self._on_set_rate)
        if progress:
            self.create_timer(0.1, self._print_progress)
        self._thread = threading.Thread(target=self.player.run, name="bag playback", daemon=True)
        self._started_by: str | None = None  # the service call that started playback, if any
        if start:
            self.start_playback()

    def start_playback(self) -> None:
        """Start the playback thread (its ``delay`` counts from now), once."""
        if self._thread.ident is None:
            self._thread.start()

    def _operated(self, service: str, handler):
        """``handler`` preceded by the start of playback: an operator's resume or play-next
        during the wait for subscribers means play now (it ends the wait)."""

        def operate(*args):
            if self._thread.ident is None:
                self._started_by = service
                self.start_playback()
            return handler(*args)

        return operate

    def _publish(self, index: int, raw: bytes) -> None:
        self._publishers[index].publish(raw)

    def _publish_clock(self) -> None:
        msg = Clock()
        msg.clock.sec, msg.clock.nanosec = divmod(self.player.bag_time_ns(), NS)
        self._clock_publisher.publish(msg)

    @staticmethod
    def _trigger(handler):
        def serve(_request, response):
            handler()
            response.success = True
            return response

        return serve

    def _on_play_next(self, _request, response):
        response.success = self._operated("~/play_next", self.player.play_next)()
        response.message = "" if response.success else "not paused, or no message left"
        return response

    def _on_seek(self, request, response):
        self.player.seek(request.time.sec * NS + request.time.nanosec)
        response.success = True
        return response

    def _on_set_rate(self, request, response):
        try:
            self.player.set_rate(request.rate)
            response.success = True
        except ValueError as error:
            self.get_logger().warning(str(error))
            response.success = False
        return response

    def _print_progress(self) -> None:
        player = self.player
        state = "PAUSED " if player.clock.paused else "RUNNING"
        elapsed = (player.bag_time_ns() - player.start_ns) / NS
        duration = (player.stop_ns - player.start_ns) / NS
        sys.stderr.write(
            f"\r[{state}]  Bag Time: {player.bag_time_ns() / NS:.6f}"
            f"  Duration: {elapsed:.6f}/{duration:.6f}  Rate: {player.clock.rate:g}  "
        )
        sys.stderr.flush()

    def matched(self, minimum: dict[str, int]) -> tuple[int, ...] | None:
        """Subscriptions per played topic when every one the graph knows of (at least
        ``minimum[topic]``, else 1) is matched with this player's publisher; else None."""
        return matched_counts(
            (
                self.count_subscribers(p.topic_name),
                p.get_subscription_count(),
                minimum.get(p.topic_name, 1),
            )
            for p in self._publishers
        )

    def spin_until_matched(self, executor, minimum: dict[str, int], timeout_s: float) -> bool:
        """Spin ``executor`` until :meth:`matched` holds and stays the same for
        :data:`~wheelclimb_sim.matching.HOLD_S`, so nothing played goes unheard; False when
        ``timeout_s`` passed first."""

        def step() -> bool:
            executor.spin_once(timeout_sec=0.05)
            return self._started_by is None  # a service call started playback: stop waiting

        return wait_matched_and_held(lambda: self.matched(minimum), step, timeout_s)

    def subscriber_counts(self) -> dict[str, int]:
        """Subscriptions matched with each played topic's publisher."""
        return {p.topic_name: p.get_subscription_count() for p in self._publishers}

    def wait_for_subscribers(self, executor) -> None:
        """Spin until each played topic has the subscribers its options expect (or their
        timeout), saying so on stderr before and after."""
        options = self.options
        expected = expected_subscribers(self.player.topics, options.wait_for_subscribers)
        if not expected:  # wait_for_subscribers 0
            return
        print(waiting_line(expected, options.wait_for_subscribers_timeout_s), file=sys.stderr)
        begun = time.monotonic()
        settled = self.spin_until_matched(
            executor, expected, options.wait_for_subscribers_timeout_s
        )
        waited_s = time.monotonic() - begun
        reached = reached_line(
            self.subscriber_counts(), expected, waited_s, settled, self._started_by
        )
        print(reached, file=sys.stderr, flush=True)

    def finished(self) -> bool:
        return self.player.finished.is_set()

    def wait_for_delivery(self, timeout_s: float = 2.0) -> None:
        """Let reliable subscribers acknowledge the last messages before the node goes (at
        most ``timeout_s`` in all: acknowledgements come with DDS heartbeats)."""
        from rclpy.duration import Duration

        deadline = time.monotonic() + timeout_s
        for publisher in self._publishers:
            remaining = max(deadline - time.monotonic(), 0.0)
            publisher.wait_for_all_acked(Duration(nanoseconds=round(remaining * 1e9)))

    def destroy_node(self) -> None:
        self.player.stop()
        if self._thread.ident is not None:
            self._thread.join(timeout=2.0)
        self.source.close()
        super().destroy_node()


def play(bag: str = "", options: PlayOptions | None = None, args: list[str] | None = None) -> int:
    """Run the player until playback ends or Ctrl-C; 0, or 2 with a message for bad input."""
    from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor

    rclpy.init(args=args)
    try:
        node = BagPlayerNode(bag, options, start=False)
    except ValueError as error:
        print(f"bag_player: error: {error}", file=sys.stderr)
        rclpy.try_shutdown()
        return 2
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    code = 0
    try:
        node.wait_for_subscribers(executor)
        node.start_playback()
        while rclpy.ok() and not node.finished():
            executor.spin_once(timeout_sec=0.1)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        error = node.player.error
        if node.finished():
            node.wait_for_delivery()
        node.destroy_node()
        rclpy.try_shutdown()
    if node.player.published and sys.stderr.isatty():
        sys.stderr.write("\n")
    if error is not None:
        print(f"bag_player: error: {error}", file=sys.stderr)
        code = 1
    return code


def main(args: list[str] | None = None) -> int:
    from wheelclimb_sim.node_parameters import ParameterSpec, exit_if_help

    argv = args if args is not None else sys.argv
    defaults = PlayOptions()
    specs = [
        ParameterSpec("bag", "", "bag path"),
        *(ParameterSpec(n, getattr(defaults, a), d) for n, (a, d) in PARAMETERS.items()),
        ParameterSpec("progress", False, "the terminal progress line (default: stderr is a tty)"),
    ]
    exit_if_help(argv, "bag_player", "A bag published at its recorded timing.", specs)
    return play(args=argv)
