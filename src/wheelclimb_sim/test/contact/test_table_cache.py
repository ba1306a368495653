"""The on-disk contact table cache: loaded tables are the built ones bit for bit; corrupt,
foreign and stale files are rebuilt; the directory follows the environment; writes are atomic."""

from __future__ import annotations

import ast
import os
import shutil
import time
from pathlib import Path

import numpy as np
import pytest
from wheelclimb_sim.contact import branches as cb
from wheelclimb_sim.contact import geometry as cg
from wheelclimb_sim.contact import table_cache as tc
from wheelclimb_sim.contact.profiles import builtin_pair

# Four times the default steps: the same code paths at a sixteenth of the branch nodes (fast).
COARSE = 4.0


def forget(monkeypatch: pytest.MonkeyPatch) -> None:
    """A new process, as far as the tables go: the in-memory caches emptied."""
    monkeypatch.setattr(cb, "_CACHE", {})
    monkeypatch.setattr(cg, "_CACHE", {})


def branches_and_geometry() -> tuple[cb.ContactBranches, cg.ContactGeometry]:
    pair = builtin_pair("scale_rig")
    branches = cb.ContactBranches.from_pair(pair, COARSE)
    return branches, cg.ContactGeometry.from_pair(pair, COARSE * cg.default_step_m(pair))


@pytest.fixture(scope="module")
def stored(tmp_path_factory) -> tuple[Path, cb.ContactBranches, cg.ContactGeometry]:
    """A cache directory holding the tables, and the tables as built."""
    directory = tmp_path_factory.mktemp("stored")
    with pytest.MonkeyPatch.context() as monkeypatch:
        monkeypatch.setenv(tc.CACHE_DIR_ENV, str(directory))
        forget(monkeypatch)
        return directory, *branches_and_geometry()


@pytest.fixture
def cache(stored, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    """A copy of the stored cache directory in use, and empty in-memory caches."""
    for path in stored[0].iterdir():
        shutil.copy(path, tmp_path)
    monkeypatch.setenv(tc.CACHE_DIR_ENV, str(tmp_path))
    forget(monkeypatch)
    return tmp_path


def forbid_builds(monkeypatch: pytest.MonkeyPatch) -> None:
    def no_build(*args, **kwargs):
        raise AssertionError("built, not loaded")

    monkeypatch.setattr(cb.ContactBranches, "__init__", no_build)
    monkeypatch.setattr(cg.ContactGeometry, "__init__", no_build)


def assert_same_attributes(loaded: object, built: object) -> None:
    """Every attribute of the same type and, for arrays and floats, the same bits."""
    mine, theirs = vars(loaded), vars(built)
    assert mine.keys() == theirs.keys()
    for name, value in theirs.items():
        assert type(mine[name]) is type(value), name
        if isinstance(value, np.ndarray):
            assert mine[name].dtype == value.dtype and mine[name].shape == value.shape, name
            assert mine[name].tobytes() == value.tobytes(), name
        elif isinstance(value, float | tuple):
            assert np.asarray(mine[name]).tobytes() == np.asarray(value).tobytes(), name


def test_loaded_tables_are_the_built_ones_bit_for_bit(stored, cache, monkeypatch):
    _, built_branches, built_geometry = stored
    assert sorted(p.name.split("-")[0] for p in cache.glob("*.npz")) == [
        "branches",
        "geometry",
        "geometry",
    ]  # fmt: skip  (the branches' own rigid table at the default step, and the coarse one)
    forbid_builds(monkeypatch)
    branches, geometry = branches_and_geometry()
    assert branches is not built_branches and geometry is not built_geometry
    assert_same_attributes(branches, built_branches)
    assert_same_attributes(geometry, built_geometry)
    rng = np.random.default_rng(11)
    y = rng.uniform(-0.9, 0.9, 200) * branches.y_grid_m[-1]
    roll = rng.uniform(-0.9, 0.9, 200) * branches.roll_grid_rad[-1]
    for side in (0, 1):
        mine, theirs = branches.evaluate(y, roll, side), built_branches.evaluate(y, roll, side)
        for name in cb.BRANCH_FIELDS:
            np.testing.assert_array_equal(mine.fields[name], theirs.fields[name], err_msg=name)
        np.testing.assert_array_equal(mine.saddle_gap_m, theirs.saddle_gap_m)
    y = rng.uniform(-0.9, 0.9, 200) * geometry.y_grid_m[-1]
    state, built_state = geometry.evaluate(y), built_geometry.evaluate(y)
    for name in vars(built_state):
        np.testing.assert_array_equal(getattr(state, name), getattr(built_state, name), name)
    assert geometry._solve_at(0.003)[0] == built_geometry._solve_at(0.003)[0]  # the solver too


@pytest.mark.parametrize("damage", ["truncated", "flipped byte", "empty", "not a zip"])
def test_a_damaged_file_is_rebuilt_with_a_warning(stored, cache, monkeypatch, damage):
    (path,) = cache.glob("branches-*.npz")
    data = path.read_bytes()
    half = len(data) // 2
    damaged = {
        "truncated": data[:half],
        "flipped byte": data[:half] + bytes([data[half] ^ 0x01]) + data[half + 1 :],  # _table
        "empty": b"",
        "not a zip": b"x" * 1000,
    }[damage]
    path.write_bytes(damaged)
    reason = "Bad CRC-32" if damage == "flipped byte" else ""  # the zip's checksum catches it
    with pytest.warns(tc.TableCacheWarning, match=f"unreadable \\({reason}") as caught:
        rebuilt, _ = branches_and_geometry()
    assert len(caught) == 1, [str(w.message) for w in caught]
    assert_same_attributes(rebuilt, stored[1])
    assert path.read_bytes() != damaged  # rewritten
    forget(monkeypatch)
    forbid_builds(monkeypatch)
    assert_same_attributes(branches_and_geometry()[0], stored[1])  # and read again


def test_the_format_key_changes_with_the_table_code(tmp_path):
    package = Path(tc.__file__).parent
    for source in package.glob("*.py"):
        shutil.copy(source, tmp_path / source.name)
    before = tc.source_key(tmp_path.glob("*.py"))
    assert before == tc.format_key()
    edited = tmp_path / "branches.py"
    edited.write_text(
        edited.read_text().replace("_WHEEL_SAMPLE_STRIDE = 4", "_WHEEL_SAMPLE_STRIDE = 5")
    )
    assert tc.source_key(tmp_path.glob("*.py")) != before


def test_the_table_building_code_imports_nothing_outside_the_hashed_package():
    # The format key hashes contact/*.py only: a table builder that came to use a module
    # elsewhere in wheelclimb_sim could change its tables without changing the key.
    package = Path(tc.__file__).parent
    for source in package.glob("*.py"):
        for node in ast.walk(ast.parse(source.read_text())):
            if isinstance(node, ast.ImportFrom) and node.module:
                names = [node.module]
            elif isinstance(node, ast.Import):
                names = [alias.name for alias in node.names]
            else:
                continue
            for name in names:
                if name.split(".")[0] == "wheelclimb_sim":
                    assert name.startswith("wheelclimb_sim.contact"), f"{source.name}: {name}"


def test_the_cache_directory_follows_the_environment(monkeypatch, tmp_path):
    for off in ("", "off", "OFF", " off "):
        monkeypatch.setenv(tc.CACHE_DIR_ENV, off)
        assert tc.cache_dir() is None, repr(off)
    monkeypatch.setenv(tc.CACHE_DIR_ENV, str(tmp_path / "tables"))
    assert tc.cache_dir() == tmp_path / "tables"
    monkeypatch.delenv(tc.CACHE_DIR_ENV)
    monkeypatch.setenv("XDG_CACHE_HOME", "/var/cache/me")
    assert tc.cache_dir() == Path("/var/cache/me/wheelclimb")
    monkeypatch.setenv("HOME", str(tmp_path))
    monkeypatch.setenv("XDG_CACHE_HOME", "relative/dir")  # ignored, as the XDG spec says
    assert tc.cache_dir() == tmp_path / ".cache" / "wheelclimb"
    monkeypatch.delenv("XDG_CACHE_HOME")
    assert tc.cache_dir() == tmp_path / ".cache" / "wheelclimb"


class _Table:
    NOT_STORED = ("pair",)

    def __init__(self, values: np.ndarray) -> None:
        self.values, self.scale, self.jumps, self.pair = values, 1.5, (0.25, -0.5), "transient"


def _restore(state: dict) -> _Table:
    table = _Table.__new__(_Table)
    vars(table).update(state, pair="given")
    return table


def test_another_format_key_is_a_miss_and_a_foreign_file_is_rebuilt(monkeypatch, tmp_path):
    monkeypatch.setenv(tc.CACHE_DIR_ENV, str(tmp_path))
    calls = []

    def build() -> _Table:
        calls.append(1)
        return _Table(np.arange(3.0))

    tc.load_or_build("toy", {"n": 3}, build, _restore)
    (old,) = tmp_path.glob("*.npz")
    monkeypatch.setattr(tc, "format_key", lambda: "other code")
    tc.load_or_build("toy", {"n": 3}, build, _restore)  # no warning: another name
    assert len(calls) == 2
    (new,) = set(tmp_path.glob("*.npz")) - {old}
    shutil.copyfile(old, new)  # a table of the old code under the new key's name
    with pytest.warns(tc.TableCacheWarning, match="another key"):
        tc.load_or_build("toy", {"n": 3}, build, _restore)
    assert len(calls) == 3
    tc.load_or_build("toy", {"n": 3}, build, _restore)  # rewritten: read now
    assert len(calls) == 3


@pytest.mark.parametrize("why", ["off", "sources unreadable"])
def test_a_disabled_cache_builds_every_time_and_touches_no_file(monkeypatch, tmp_path, why):
    if why == "off":
        monkeypatch.setenv(tc.CACHE_DIR_ENV, "off")
        monkeypatch.chdir(tmp_path)
    else:  # a zipped install: no format key to trust
        monkeypatch.setenv(tc.CACHE_DIR_ENV, str(tmp_path))
        monkeypatch.setattr(tc, "format_key", lambda: None)
    calls = []

    def build() -> _Table:
        calls.append(1)
        return _Table(np.arange(3.0))

    for _ in range(2):
        tc.load_or_build("toy", {"n": 3}, build, _restore)
    assert len(calls) == 2
    assert not any(tmp_path.iterdir())


def test_an_unwritable_directory_warns_and_keeps_the_table(monkeypatch, tmp_path):
    (tmp_path / "a_file").write_text("")
    monkeypatch.setenv(tc.CACHE_DIR_ENV, str(tmp_path / "a_file" / "cache"))
    with pytest.warns(tc.TableCacheWarning, match="not written"):
        table = tc.load_or_build("toy", {"n": 3}, lambda: _Table(np.arange(3.0)), _restore)
    np.testing.assert_array_equal(table.values, np.arange(3.0))


def test_a_write_cut_short_leaves_no_file_under_the_tables_name(monkeypatch, tmp_path):
    # A process killed while writing leaves at most its temporary file (dot-named, never read),
    # never a half table under the table's name: the name appears by os.replace only.
    monkeypatch.setenv(tc.CACHE_DIR_ENV, str(tmp_path))
    real_savez = np.savez

    def killed(file, **arrays):
        real_savez(file, **arrays)
        file.truncate(100)
        raise KeyboardInterrupt  # what a kill signal does to the writer, short of SIGKILL

    monkeypatch.setattr(tc.np, "savez", killed)
    with pytest.raises(KeyboardInterrupt):
        tc.load_or_build("toy", {"n": 3}, lambda: _Table(np.arange(3.0)), _restore)
    assert list(tmp_path.glob("*.npz")) == []
    monkeypatch.setattr(tc.np, "savez", real_savez)
    tc.load_or_build("toy", {"n": 3}, lambda: _Table(np.arange(3.0)), _restore)
    (path,) = tmp_path.glob("*.npz")
    assert path.stat().st_mode & 0o777 == 0o644
    table = tc.load_or_build("toy", {"n": 3}, lambda: pytest.fail("built again"), _restore)
    assert (table.scale, table.jumps, table.pair) == (1.5, (0.25, -0.5), "given")


def test_a_table_attribute_that_cannot_be_stored_is_an_error(monkeypatch, tmp_path):
    monkeypatch.setenv(tc.CACHE_DIR_ENV, str(tmp_path))
    table = _Table(np.arange(3.0))
    table.name = "a string"
    with pytest.raises(TypeError, match="'name'"):
        tc.load_or_build("toy", {"n": 3}, lambda: table, _restore)


def test_writing_removes_unused_tables_and_orphans_and_nothing_else(monkeypatch, tmp_path):
    # Stale code versions would otherwise pile up (33 MB a rig branch table): a table file not
    # read or written for UNUSED_DAYS and a killed writer's temporary file older than an hour
    # go when a table is next written; a table in use, and files not named by the cache, stay.
    monkeypatch.setenv(tc.CACHE_DIR_ENV, str(tmp_path))
    tc.load_or_build("toy", {"n": 1}, lambda: _Table(np.arange(1.0)), _restore)
    (in_use,) = tmp_path.glob("toy-*.npz")
    days = 86400.0
    old = time.time() - (tc.UNUSED_DAYS + 1.0) * days
    names = {
        "stale": "branches-" + "0" * 32 + ".npz",
        "orphan": ".branches-" + "1" * 32 + "-abc_123.tmp",
        "fresh orphan": ".branches-" + "2" * 32 + "-x.tmp",
        "foreign": "my-data.npz",
        "foreign tmp": ".notes.tmp",
    }
    for label, name in names.items():
        (tmp_path / name).write_bytes(b"")
        mtime = time.time() - 600.0 if label == "fresh orphan" else old
        os.utime(tmp_path / name, (mtime, mtime))
    os.utime(in_use, (old, old))
    tc.load_or_build("toy", {"n": 1}, lambda: pytest.fail("built"), _restore)  # read: in use
    tc.load_or_build("toy", {"n": 2}, lambda: _Table(np.arange(2.0)), _restore)  # a write
    left = {path.name for path in tmp_path.iterdir()}
    assert names["stale"] not in left and names["orphan"] not in left
    assert {in_use.name, names["fresh orphan"], names["foreign"], names["foreign tmp"]} <= left
    assert len(left) == 5  # and the new table
