"""``wheelclimb-bag`` on bad input: a clear message, exit code 2, no traceback, nothing written or
overwritten; and the subcommands that need no ROS graph, end to end."""

from __future__ import annotations

import json

import pytest
from bag_factory import foreign_bag, imu_bag
from test_info import KINDS, bad_bag
from wheelclimb_bag.cli import main


def tree(path) -> dict[str, bytes]:
    return {str(p): p.read_bytes() for p in sorted(path.rglob("*")) if p.is_file()}


def run_bad(capsys, argv: list[str], *, match: str) -> None:
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "Traceback" not in err and match in err, err


# An empty bag is a fact info reports (0 messages), not an error; nothing to play is one.
CASES = [(c, k) for c in ("play", "info") for k in KINDS if (c, k) != ("info", "no_messages")]


@pytest.mark.parametrize(("command", "kind"), CASES)
def test_a_bad_bag_is_refused_before_anything_starts(tmp_path, capsys, command, kind):
    path = bad_bag(tmp_path, kind)
    before = tree(tmp_path)
    run_bad(capsys, [command, str(path)], match="error")
    assert tree(tmp_path) == before


@pytest.mark.parametrize(
    ("options", "match"),
    [
        (["--rate", "0"], "rate must be"),
        (["--rate", "-2"], "rate must be"),
        (["--topics", "/not/there"], "no topic /not/there"),
        (["--topics", "(("], "bad topic expression"),
        (["--exclude", ".*"], "no topic left"),
        (["--remap", "/wheelclimb/imu"], "FROM:=TO"),
        (["--start-offset", "5"], "past the bag's end"),
        (["--clock", "-1"], "clock_hz"),
        (["--wait-for-subscribers", "-1"], "wait_for_subscribers must be"),
        (["--wait-for-subscribers-timeout", "nan"], "wait_for_subscribers_timeout_s"),
    ],
)
def test_bad_play_options_are_refused(tmp_path, capsys, options, match):
    imu_bag(tmp_path / "bag", 10)
    run_bad(capsys, ["play", str(tmp_path / "bag"), *options], match=match)


def test_a_type_not_built_here_is_named(tmp_path, capsys):
    foreign_bag(tmp_path / "bag")
    run_bad(capsys, ["play", str(tmp_path / "bag")], match="foreign_msgs/msg/Reading")


@pytest.mark.parametrize("command", ["record", "import-csv"])
def test_an_existing_output_is_never_overwritten(tmp_path, capsys, command):
    out = tmp_path / "out"
    out.mkdir()
    (out / "precious.txt").write_text("keep")
    (tmp_path / "log.csv").write_text("t_s,lateral_accel_mps2\n0,0\n0.01,1\n")
    source = {"record": ["--all"], "import-csv": [str(tmp_path / "log.csv")]}[command]
    argv = [command, *source, "-o", str(out)]
    run_bad(capsys, argv, match="exists already")
    assert tree(out) == {str(out / "precious.txt"): b"keep"}


def test_record_needs_topics_or_all(tmp_path, capsys):
    run_bad(capsys, ["record", "-o", str(tmp_path / "x")], match="--all")
    run_bad(capsys, ["record", "/a", "--all", "-o", str(tmp_path / "x")], match="--all")
    assert not (tmp_path / "x").exists()


def test_info_json_and_reindex_end_to_end(tmp_path, capsys):
    imu_bag(tmp_path / "bag", 30)
    (tmp_path / "bag" / "metadata.yaml").unlink()  # as a killed recorder leaves it
    run_bad(capsys, ["info", str(tmp_path / "bag")], match="reindex")
    assert main(["reindex", str(tmp_path / "bag")]) == 0
    assert "30 messages" in capsys.readouterr().out
    assert main(["info", str(tmp_path / "bag"), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["messages"] == 30
