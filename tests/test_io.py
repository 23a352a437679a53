import os
import stat

import pytest

from shapemotion._io import atomic_write, check_out_dir, write_outputs
from shapemotion.errors import OutputError


def test_atomic_write_leaves_no_temp_files_and_a_normal_mode(tmp_path):
    target = tmp_path / "sub" / "a.txt"
    atomic_write(target, "hello")
    assert target.read_text() == "hello"
    assert [p.name for p in target.parent.iterdir()] == ["a.txt"]
    mask = os.umask(0)
    os.umask(mask)
    assert stat.S_IMODE(target.stat().st_mode) == 0o666 & ~mask


def test_interrupted_write_keeps_the_old_file(tmp_path, monkeypatch):
    target = tmp_path / "r.json"
    atomic_write(target, "old")

    def boom(*a):
        raise KeyboardInterrupt

    monkeypatch.setattr(os, "replace", boom)
    with pytest.raises(KeyboardInterrupt):
        write_outputs({target: "new"})
    assert target.read_text() == "old"
    assert [p.name for p in tmp_path.iterdir()] == ["r.json"]


def test_out_dir_that_is_a_file_is_refused(tmp_path):
    f = tmp_path / "x"
    f.write_text("")
    with pytest.raises(ValueError, match="exists and is not a directory"):
        check_out_dir(f)


def _listing(folder):
    return sorted(p.name for p in folder.iterdir())


def test_a_directory_in_place_of_one_output_writes_none_of_the_set(tmp_path):
    (tmp_path / "report.json").write_text("old json")
    (tmp_path / "report.md").mkdir()
    with pytest.raises(OutputError, match=r"report\.md: it is a directory"):
        write_outputs(
            {
                tmp_path / "report.json": "new",
                tmp_path / "report.md": "new",
                tmp_path / "figure.png": b"\x89PNG",
            }
        )
    assert (tmp_path / "report.json").read_text() == "old json"
    assert _listing(tmp_path) == ["report.json", "report.md"]


def test_a_rename_failing_midway_restores_the_whole_old_set(tmp_path, monkeypatch):
    # Three targets; the new file of the second one cannot be renamed into place. The
    # first, already published, must be taken back and the old files restored.
    for name in ("a.txt", "b.txt", "c.txt"):
        (tmp_path / name).write_text(f"old {name}")
    real = os.replace
    calls = []

    def flaky(src, dst):
        calls.append((str(src), str(dst)))
        if (
            str(dst).endswith("b.txt")
            and ".shapemotion-staging-" in str(src)
            and ".old." not in str(src)
        ):
            raise PermissionError(13, "Permission denied")
        return real(src, dst)

    monkeypatch.setattr(os, "replace", flaky)
    with pytest.raises(OutputError, match=r"cannot write .*b\.txt: Permission denied"):
        write_outputs({tmp_path / n: f"new {n}" for n in ("a.txt", "b.txt", "c.txt")})
    for name in ("a.txt", "b.txt", "c.txt"):
        assert (tmp_path / name).read_text() == f"old {name}"
    assert _listing(tmp_path) == ["a.txt", "b.txt", "c.txt"]  # no staging folder left
    assert len(calls) >= 4  # a aside, a in, b aside, b in (fails) ... then the undo


def test_a_new_set_replaces_the_old_and_leaves_nothing_else(tmp_path):
    (tmp_path / "x.json").write_text("old")
    write_outputs({tmp_path / "x.json": "new", tmp_path / "y.md": "y"})
    assert (tmp_path / "x.json").read_text() == "new"
    assert _listing(tmp_path) == ["x.json", "y.md"]


def test_outputs_in_two_folders_are_one_set(tmp_path):
    (tmp_path / "d1").mkdir()
    (tmp_path / "d2").mkdir()
    (tmp_path / "d2" / "b").mkdir()  # cannot be replaced by a file
    with pytest.raises(OutputError):
        write_outputs({tmp_path / "d1" / "a": "a", tmp_path / "d2" / "b": "b"})
    assert _listing(tmp_path / "d1") == []


def test_a_none_output_removes_the_old_file_within_the_set(tmp_path):
    (tmp_path / "best.toml").write_text("old")
    assert write_outputs({tmp_path / "a.json": "new", tmp_path / "best.toml": None}) == [
        tmp_path / "a.json"
    ]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.json"]
    # a set refused before publishing removes nothing
    (tmp_path / "best.toml").write_text("old")
    (tmp_path / "b.png").mkdir()  # a directory where an output must go
    with pytest.raises(OutputError):
        write_outputs({tmp_path / "best.toml": None, tmp_path / "b.png": b"x"})
    assert (tmp_path / "best.toml").read_text() == "old"
    assert write_outputs({tmp_path / "gone.gif": None}) == []  # nothing to remove: no error
