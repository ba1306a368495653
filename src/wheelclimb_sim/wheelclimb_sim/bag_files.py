"""A bag directory checked before any reader opens it, so every tool says the same of it.

The one place that says what a rosbag2 directory without ``metadata.yaml`` means (its recorder
did not finish: ``wheelclimb-bag reindex`` makes it readable); the bag tools and the offline
diagnostics (``wheelclimb-diag detect --bag``, ``score --bag``) both call it.
"""

from __future__ import annotations

from pathlib import Path

#: rosbag2 storage plugin -> its files' suffix.
STORAGE_SUFFIXES = {"mcap": ".mcap", "sqlite3": ".db3"}


def check_bag_path(path: str | Path) -> None:
    """Raise ValueError saying what is wrong when ``path`` cannot be a readable bag.

    Args:
        path: a bag directory (or one storage file).

    Raises:
        ValueError: no such path; a directory without metadata.yaml, naming ``wheelclimb-bag
            reindex`` when it holds storage files (a recorder killed before it closed).
    """
    path = Path(path)
    if not path.exists():
        raise ValueError(f"{path}: no such bag")
    if path.is_dir() and not (path / "metadata.yaml").is_file():
        if any(any(path.glob(f"*{suffix}")) for suffix in STORAGE_SUFFIXES.values()):
            raise ValueError(
                f"{path}: no metadata.yaml: its recorder did not finish;"
                f" run `wheelclimb-bag reindex {path}` first"
            )
        raise ValueError(f"{path}: not a rosbag2 bag (no metadata.yaml)")
