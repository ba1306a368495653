"""The shell examples of the docs and how each is tested (pure: no ROS, no processes).

Every fenced ``sh`` block of README.md and of the pages it links carries a marker, an HTML
comment on the line just before the fence (invisible on the rendered page, visible in the text):

    <!-- doc-test: skip: REASON -->

    <!-- doc-test: run
    given: COMMAND            inputs the block assumes, made first (one line each, optional)
    replace: OLD => NEW       a smaller input for a slow command (every OLD must occur)
    check: COMMAND            what the text promises, checked after the block (optional)
    -->

``run`` blocks are run by test/test_doc_blocks.py on every ``make test`` (bash, ``set -e -o
pipefail``, in a temporary directory with ``. ./env.sh`` and ``bags/`` of the repository).
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path

MARKER_START = "<!-- doc-test:"
MARKER_END = "-->"
FENCE = re.compile(r"^```(\w*)\s*$")
#: The pages besides README.md's own links whose examples are held to the same rule.
PAGE_GLOBS = ("docs/*.md", "src/*/docs/*.md", "src/*/docs/*/README.md", "bags/README.md")
LINK = re.compile(r"\]\(([^)#\s]+\.md)(?:#[^)]*)?\)")


@dataclass(frozen=True)
class Marker:
    """How a block is tested: ``action`` "run" or "skip" (with its ``reason``)."""

    action: str
    reason: str = ""
    given: tuple[str, ...] = ()
    replace: tuple[tuple[str, str], ...] = ()
    check: tuple[str, ...] = ()


@dataclass(frozen=True)
class Block:
    """One fenced ``sh`` block: its page, the line of its opening fence (1-based), its text."""

    page: Path
    line: int
    text: str
    marker: Marker | None = field(default=None)

    @property
    def name(self) -> str:
        return f"{self.page}:{self.line}"


def parse_marker(comment: str) -> Marker:
    """The marker of a ``<!-- doc-test: ... -->`` comment.

    Raises:
        ValueError: not a doc-test comment, an unknown action or clause, a skip without a
            reason, a ``replace`` without ``=>``.
    """
    if not (comment.startswith(MARKER_START) and comment.endswith(MARKER_END)):
        raise ValueError(f"not a doc-test marker: {comment!r}")
    body = comment[len(MARKER_START) : -len(MARKER_END)].strip()
    head, _, rest = body.partition("\n")
    action, _, reason = (part.strip() for part in head.partition(":"))
    if action == "skip":
        if not reason or rest.strip():
            raise ValueError(f"a skip marker is one line with its reason: {comment!r}")
        return Marker("skip", reason=reason)
    if action != "run" or reason:
        raise ValueError(f"doc-test marker must be 'run' or 'skip: REASON', got {head!r}")
    clauses: dict[str, list] = {"given": [], "replace": [], "check": []}
    for line in filter(None, (line.strip() for line in rest.splitlines())):
        key, _, value = (part.strip() for part in line.partition(":"))
        if key not in clauses or not value:
            raise ValueError(f"marker clause must be given/replace/check: VALUE, got {line!r}")
        if key == "replace":
            old, arrow, new = (part.strip() for part in value.partition("=>"))
            if not arrow or not old:
                raise ValueError(f"replace needs 'OLD => NEW', got {line!r}")
            value = (old, new)
        clauses[key].append(value)
    return Marker(
        "run",
        given=tuple(clauses["given"]),
        replace=tuple(clauses["replace"]),
        check=tuple(clauses["check"]),
    )


def sh_blocks(page: Path, text: str) -> list[Block]:
    """Every fenced ``sh`` block of a Markdown page, with its marker (None when it has none).

    Raises:
        ValueError: a marker that does not parse, or a block that is never closed.
    """
    lines = text.splitlines()
    blocks = []
    index = 0
    while index < len(lines):
        fence = FENCE.match(lines[index])
        if fence is None:
            index += 1
            continue
        end = next((j for j in range(index + 1, len(lines)) if lines[j].startswith("```")), None)
        if end is None:
            raise ValueError(f"{page}:{index + 1}: code block never closed")
        if fence.group(1) == "sh":
            body = "\n".join(lines[index + 1 : end]) + "\n"
            blocks.append(Block(page, index + 1, body, _marker_before(page, lines, index)))
        index = end + 1
    return blocks


def _marker_before(page: Path, lines: list[str], fence: int) -> Marker | None:
    if fence == 0 or not lines[fence - 1].rstrip().endswith(MARKER_END):
        return None
    start = next((j for j in range(fence - 1, -1, -1) if MARKER_START in lines[j]), None)
    if start is None:
        return None
    comment = "\n".join(lines[start:fence]).strip()
    try:
        return parse_marker(comment)
    except ValueError as error:
        raise ValueError(f"{page}:{start + 1}: {error}") from None


def script(block: Block) -> str:
    """The bash text that tests a ``run`` block: its inputs, the block with its replacements,
    its checks.

    Raises:
        ValueError: the block is not marked ``run``, or a ``replace`` target is not in it.
    """
    marker = block.marker
    if marker is None or marker.action != "run":
        raise ValueError(f"{block.name}: not marked 'run'")
    body = block.text
    for old, new in marker.replace:
        if old not in body:
            raise ValueError(f"{block.name}: replace target {old!r} is not in the block")
        body = body.replace(old, new)
    parts = ["# given", *marker.given, "# the block", body, "# check", *marker.check]
    return "\n".join(parts) + "\n"


def doc_pages(root: Path) -> list[Path]:
    """README.md, every page it links (relative .md links) and the pages of :data:`PAGE_GLOBS`,
    relative to ``root``, each once."""
    readme = root / "README.md"
    linked = {(root / target).resolve() for target in LINK.findall(readme.read_text())}
    globbed = {path.resolve() for pattern in PAGE_GLOBS for path in root.glob(pattern)}
    pages = {p for p in linked | globbed if p.is_file()}
    return [Path("README.md"), *sorted(p.relative_to(root.resolve()) for p in pages)]
