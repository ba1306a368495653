"""Named float columns of a recording's CSV, for the offline tools (no ROS import)."""

from __future__ import annotations

import csv
import io
import math
import warnings
from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np


def read_columns(
    path: Path,
    required: Sequence[str],
    optional: Sequence[str] = (),
    options: Mapping[str, str] | None = None,
) -> dict[str, np.ndarray]:
    """The ``required`` columns and those of ``optional`` present, as float arrays.

    ValueError naming the file and what is wrong: a missing required column (and the option of
    ``options``, column name -> command-line option, that names another), no data rows, an
    empty or non-numeric cell. NaN/Inf cells are kept (the consumers reject them and say so). A
    last row without its newline is a warning: with fewer cells than the header (a writer that
    died mid-row) it is left out; with all its cells (as many tools write) it is kept, though its
    last number may be cut short.
    """
    text = path.read_text(encoding="utf-8")
    if text and not text.endswith("\n") and "\n" in text:
        head, last = text.split("\n", 1)[0], text.rsplit("\n", 1)[1]
        if last.count(",") < head.count(","):
            message = f"{path}: last row cut short (writer stopped mid-row): left out"
            text = text[: text.rindex("\n") + 1]
        else:
            message = f"{path}: last row has no newline: kept, its last number may be cut short"
        warnings.warn(message, stacklevel=2)
    reader = csv.DictReader(io.StringIO(text, newline=""))
    header = reader.fieldnames or []
    missing = [name for name in required if name not in header]
    if missing:
        hints = [f"{options[name]} NAME" for name in missing if name in (options or {})]
        hint = f"; name the file's with {', '.join(hints)}" if hints else ""
        raise ValueError(f"{path}: missing column(s) {', '.join(missing)}; has {header}{hint}")
    rows = list(reader)
    if not rows:
        raise ValueError(f"{path}: no data rows")
    columns = {}
    for name in (*required, *(n for n in optional if n in header)):
        try:
            columns[name] = np.array([float(row[name]) for row in rows])
        except (TypeError, ValueError) as error:
            raise ValueError(f"{path}: column {name}: {error}") from None
    return columns


def finite_or_none(value: float) -> float | None:
    """JSON has no NaN/Inf: a non-finite number is written as null."""
    return value if math.isfinite(value) else None
