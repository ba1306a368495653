"""rig_node's parameters: the docs' table and the shipped example file agree with the node's."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

pytest.importorskip("wheelclimb_msgs", reason="the rig node needs the built workspace")

from wheelclimb_sim.node_parameters import parameters_markdown
from wheelclimb_sim.rig.node import PARAMETERS

pytestmark = pytest.mark.ros
PACKAGE = Path(__file__).resolve().parents[1]
DOC = PACKAGE / "docs" / "parameters.md"
EXAMPLE = PACKAGE / "config" / "rig_node.yaml"
BEGIN = "<!-- rig_node parameters: generated, do not edit by hand -->\n"
END = "\n<!-- end of rig_node parameters -->"


def test_the_docs_table_is_the_nodes_parameters():
    text = DOC.read_text()
    table = text[text.index(BEGIN) + len(BEGIN) : text.index(END)]
    assert table == parameters_markdown(PARAMETERS), (
        "docs/parameters.md's rig_node table differs from rig/node.py's PARAMETERS; paste "
        "node_parameters.parameters_markdown(PARAMETERS) between its markers"
    )


def test_the_example_file_sets_every_parameter_with_its_type_and_range():
    """ROS ignores a name the node does not declare: a typo in the file would go unnoticed."""
    values = yaml.safe_load(EXAMPLE.read_text())["rig_node"]["ros__parameters"]
    specs = {spec.name: spec for spec in PARAMETERS}
    assert sorted(values) == sorted(specs)
    for name, value in values.items():
        spec = specs[name]
        assert type(value) is type(spec.default), name
        if spec.value_range is not None:
            assert spec.value_range[0] <= value <= spec.value_range[1], name
        assert value == spec.default, f"{name}: the example shows the defaults"
