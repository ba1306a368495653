"""The train and the control car on two hosts (issue 20.2-20.4): two network namespaces joined by
a veth pair of the test's own (test/two_hosts.py), discovery limited to that link.

The train's namespace runs rig_node (real time), diagnostics_node and criteria_node (and the
recorder where a test records); the control car's runs the campaign and an observer of its
events. A campaign across the link decides as the same campaign on one host; with the link set
down mid-run or between runs, or the train's diagnostics node killed, the campaign stops
fail-safe within its stated bound and starts no run it cannot see; the train's bag holds every
sample the rig published; a killed campaign, restarted, waits for the rig's run to end; no
packet leaves the namespaces. One try each (the 10- and 5-try figures:
src/wheelclimb_campaign/benchmarks/link_faults.py).
"""

from __future__ import annotations

import json
import signal
import time

import pytest

pytest.importorskip("rclpy", reason="system tests need the built workspace (make test)")

import two_hosts
from ros_support import ctrl_c
from rtps_sniffer import RtpsSniffer, up_interfaces
from two_hosts import QUIET, events, finish, in_a_run, link_down, start_campaign

pytestmark = [
    pytest.mark.ros,
    pytest.mark.slow,
    pytest.mark.skipif(two_hosts.unavailable() is not None, reason=str(two_hosts.unavailable())),
]
#: liveness.LivenessSettings: the rig's samples silent 0.75 s in a run; a node's status (every 1 s)
#: silent 2 s. The campaign's processing lagged up to ~0.5 s on a loaded machine (link_faults.py).
HEARTBEAT_TIMEOUT_S = 2.0
LINK_DOWN_S = 2.0
LOOP_S = 0.5  # the campaign's loop, its status over loopback, and a loaded machine
LINK_DOWN_BOUND_S = 1.5  # issue 20's target for the link down mid-run (two_hosts.md)
#: +1 deg, 2 mm over 1 m: a campaign that steps up at 2 m/s and stops at 3 (17 Dec figures).
DECIDING = ("--speeds-mps", "2", "3", "--yaw-deg", "1", "--misalignment-mm", "2")


@pytest.fixture(scope="module")
def pair(ros_env):
    """The two namespaces, removed at the end (also when a test fails), and the host's
    interfaces' packet counters from before they were made."""
    before = two_hosts.host_tx_packets()
    sniffer = RtpsSniffer(up_interfaces()).start()  # the host's own, but loopback
    hosts = two_hosts.HostPair(ros_env)
    try:
        yield hosts, (before, sniffer)
    finally:
        sniffer.stop()
        hosts.remove()


@pytest.fixture(scope="module")
def train(pair, executable):
    """The train side running in its namespace."""
    hosts, _ = pair
    side = two_hosts.Train(hosts, executable)
    assert side.rig_out.wait_for("rig ready", 300.0), side.rig_out.text()
    return side


@pytest.fixture(scope="module")
def observer(pair):
    hosts, _ = pair
    return hosts.observe()[1]


def stopped_fail_safe(observer, since_s: float, process, output) -> dict:
    """The campaign's one stop event after ``since_s``: fail-safe (exit code 3), after its first
    run started and before a second."""
    code, result = finish(process, output)
    (stop,) = events(observer, since_s, "stop")
    assert code == 3 and stop["kind"] == "fail_safe", (result, output.text())
    assert len(events(observer, since_s, "start_run")) == 1
    return stop


def decisions(out) -> list[tuple[float, str, list[str], int]]:
    """(speed, decision, alarm states, peaks) per run of the report in ``out``; the states
    without a leading STALE (the state a run starts in is what the alarm said before it: the
    diagnostics node's start or the previous campaign's tail, not the run's own)."""
    report = json.loads((out / "campaign.json").read_text())
    return [(d["speed_mps"], d["decision"],
             d["alarm_states"][1:] if d["alarm_states"][:1] == ["STALE"] else d["alarm_states"],
             len(d["peaks"])) for d in report["details"]]  # fmt: skip


def test_with_no_rig_the_campaign_gives_up_within_10_s_naming_the_service(pair, executable,
                                                                          tmp_path):  # fmt: skip
    """First, before the train side starts: nothing across the link. Issue 21: nonzero exit
    within 10 s of the command (the interpreter's start included), one line naming the service."""
    hosts, _ = pair
    start_s = time.monotonic()
    command = [executable("wheelclimb_campaign", "wheelclimb-campaign"), "run",
               "--speeds-mps", "2", "--out", tmp_path / "c"]  # fmt: skip
    process, output = hosts.start("car", command)
    assert process.wait(timeout=30) == 2
    elapsed_s = time.monotonic() - start_s
    time.sleep(0.1)  # the reader's last line
    last = output.lines[-1][1]
    assert last == ("wheelclimb-campaign run: error: gave up after 4 s: no /wheelclimb/start_run "
                    "service (is rig_node running?)"), output.text()  # fmt: skip
    assert elapsed_s < 10.0, elapsed_s


def test_a_campaign_across_the_link_decides_as_on_one_host(pair, train, observer, executable,
                                                           tmp_path):  # fmt: skip
    hosts, _ = pair
    assert hosts.interfaces("car") == sorted(["lo", hosts.veth["car"]])  # nothing but the link
    one_host = start_campaign(hosts, executable, "train", tmp_path / "one", "same", *DECIDING)
    code_one, result_one = finish(*one_host)
    across = start_campaign(hosts, executable, "car", tmp_path / "two", "same", *DECIDING)
    code_two, result_two = finish(*across)
    assert (code_two, result_two) == (code_one, result_one)
    assert decisions(tmp_path / "two") == decisions(tmp_path / "one")
    assert len({run[1] for run in decisions(tmp_path / "one")}) == 2, result_one  # up, stop


def test_link_down_mid_run_stops_fail_safe_and_the_train_records_every_sample(
    pair, train, observer, executable, tmp_path
):
    from rosbags.rosbag2 import Reader

    hosts, _ = pair
    bag = tmp_path / "train_bag"
    recorder, recorder_out = hosts.start("train", [
        executable("wheelclimb_bag", "wheelclimb-bag"), "record", "-o", bag,
        "/wheelclimb/imu", "/wheelclimb/wheel_forces", "/wheelclimb/state"])  # fmt: skip
    assert recorder_out.wait_for("recording /wheelclimb/imu", 60.0), recorder_out.text()
    since, process, output = in_a_run(hosts, executable, observer, tmp_path / "c", "linkmid", "2")
    time.sleep(0.3)  # samples flowing
    down_s = link_down(hosts, LINK_DOWN_S)
    stop = stopped_fail_safe(observer, since, process, output)
    assert 0.0 < stop["t"] - down_s <= LINK_DOWN_BOUND_S, (stop, down_s)
    assert train.rig_out.wait_for("run linkmid-01-2mps", 10.0), train.rig_out.text()
    ctrl_c(recorder)
    with Reader(bag) as reader:
        counts = {c.topic: c.msgcount for c in reader.connections}
    ((run_id, (published, _)),) = train.runs("linkmid").items()
    assert (run_id, published) == ("linkmid-01-2mps", counts["/wheelclimb/imu"]), counts
    assert counts["/wheelclimb/wheel_forces"] == counts["/wheelclimb/imu"]


def test_link_down_between_runs_stops_and_starts_no_run_it_cannot_see(
    pair, train, observer, executable, tmp_path
):
    hosts, _ = pair
    since = time.monotonic()
    process, output = start_campaign(hosts, executable, "car", tmp_path / "c", "linkgap", *QUIET)
    # The rig's result is out: the campaign is settling (1 s) before its next run.
    assert train.rig_out.wait_for("run linkgap-01-2mps", 150.0), train.rig_out.text()
    down_s = link_down(hosts, LINK_DOWN_S)
    stop = stopped_fail_safe(observer, since, process, output)
    # The last status heard came before the link went down: silent 2 s after it at most.
    assert 0.0 < stop["t"] - down_s <= HEARTBEAT_TIMEOUT_S + LOOP_S, (stop, down_s)
    time.sleep(1.0)  # a request sent into the dead link would reach the rig now
    assert list(train.runs("linkgap")) == ["linkgap-01-2mps"]


def test_a_killed_campaign_restarted_waits_for_the_rigs_run_to_end(
    pair, train, observer, executable, tmp_path
):
    hosts, _ = pair
    # 10 s: the restarted campaign is up (Python and rclpy 2-4 s on a loaded machine, discovery
    # across the link up to 3 s, Fast DDS's announcement period) before the run is over.
    _, killed, _ = in_a_run(hosts, executable, observer, tmp_path / "a", "killed", "10")
    killed.send_signal(signal.SIGKILL)
    again = start_campaign(hosts, executable, "car", tmp_path / "b", "again", "--speeds-mps", "2",
                     "--misalignment-mm", "2", "--duration-s", "1")  # fmt: skip
    code, result = finish(*again)
    assert code == 0 and result["runs"][0]["alarm"] == "NORMAL", again[1].text()
    said = again[1].text()
    assert "rig_node busy with run 'killed-01-2mps'" in said, (said, train.rig_out.text())
    runs = train.runs("")
    assert list(runs)[-2:] == ["killed-01-2mps", "again-01-2mps"]  # the killed run ran out
    published, samples = runs["killed-01-2mps"]
    assert published == samples  # all of it: a dead campaign stops nothing


def test_the_trains_diagnostics_node_killed_stops_the_campaign(
    pair, train, observer, executable, tmp_path
):
    hosts, _ = pair
    # After the other campaigns: the restarted node's first samples may be slow (a loaded machine).
    since, process, output = in_a_run(hosts, executable, observer, tmp_path / "c", "diagkill", "2")
    train.diagnostics.send_signal(signal.SIGKILL)
    killed_s = time.monotonic()
    try:
        stop = stopped_fail_safe(observer, since, process, output)
    finally:
        train.start_diagnostics()
    assert "diagnostics_node silent" in stop["reason"], stop
    assert 0.0 < stop["t"] - killed_s <= HEARTBEAT_TIMEOUT_S + LOOP_S, (stop, killed_s)


def test_no_packet_left_the_namespaces(pair):
    """Runs last: every process the module started (still running) is in a namespace of the
    pair, and the host's interfaces (but loopback) sent next to nothing while the module ran:
    nothing at all when no other process on the machine talks; others (a package download)
    may send some, but a leak of the train's 400 Hz streams would be of the link's order."""
    hosts, (before, sniffer) = pair
    assert not hosts.in_host_namespace(), "a process ran in the host's network namespace"
    link = hosts.veth_tx_packets()
    sent = {name: n - before.get(name, 0) for name, n in two_hosts.host_tx_packets().items()}
    assert sum(sent.values()) * 100 <= link, (sent, link)
    # Not one DDS packet on the host's interfaces, sent or received (rtps_sniffer.py).
    assert not sniffer.errors, sniffer.errors  # each interface was read to the end
    assert sum(sniffer.counts.values()) == 0, (dict(sniffer.counts), dict(sniffer.frames))
