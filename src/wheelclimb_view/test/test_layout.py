"""The shipped Foxglove layout: every panel placed and configured, every message path on a
channel the live view serves and a field its schema has."""

from __future__ import annotations

import json
import re
from pathlib import Path

from wheelclimb_diag.peak_counter import AlarmState
from wheelclimb_view.channels import BRIDGED, schema_text
from wheelclimb_view.derived import SCHEMAS

LAYOUT = Path(__file__).resolve().parents[1] / "layouts" / "wheelclimb.json"
TOPICS = {c.topic: c.msgtype for c in BRIDGED}


def layout() -> dict:
    return json.loads(LAYOUT.read_text())


def placed(node) -> list[str]:
    """The panel ids of a mosaic tree."""
    if isinstance(node, str):
        return [node]
    return placed(node["first"]) + placed(node["second"])


def paths(config) -> list[str]:
    """Every message path in a panel's configuration."""
    if isinstance(config, dict):
        found = [v for k, v in config.items() if k in ("value", "path", "topicPath")]
        return found + [p for v in config.values() for p in paths(v)]
    if isinstance(config, list):
        return [p for v in config for p in paths(v)]
    return []


def test_every_panel_is_placed_once_and_configured():
    doc = layout()
    ids = placed(doc["layout"])
    assert sorted(ids) == sorted(doc["configById"]), ids
    assert len(set(ids)) == len(ids)


def test_every_path_is_a_served_channel_and_a_field_of_its_schema():
    doc = layout()
    all_paths = paths(doc["configById"])
    assert len(all_paths) >= 10, all_paths
    for path in all_paths:
        topic, field = re.fullmatch(r"(/[\w/]+)\.(\w+)(?:\.\w+)*", path).groups()
        if topic in SCHEMAS:
            assert field in SCHEMAS[topic]["properties"], path
        else:
            own = schema_text(TOPICS[topic]).split("=" * 80)[0]
            assert re.search(rf"^\S+ {field}\b", own, re.MULTILINE), path
    rendered = doc["configById"]["DiagnosticSummary!nodes"]["topicToRender"]
    assert rendered in TOPICS


def test_the_alarm_indicator_names_and_colours_every_state():
    rules = layout()["configById"]["Indicator!alarm"]["rules"]
    assert [(r["rawValue"], r["label"]) for r in rules] == [
        (str(int(s)), s.name) for s in AlarmState
    ]
    assert len({r["color"] for r in rules}) == len(rules)
