"""The staged output directory: all or nothing, reports moved last."""

from __future__ import annotations

import pytest

from flexarm.exceptions import ParameterError
from flexarm.study._output import staged_directory


def test_new_directory_appears_only_on_success(tmp_path):
    out = tmp_path / "results"
    with staged_directory(out) as stage:
        (stage / "a.csv").write_text("1\n")
        (stage / "report.md").write_text("# r\n")
        assert not out.exists()
        assert stage.parent == tmp_path
    assert sorted(p.name for p in out.iterdir()) == ["a.csv", "report.md"]
    assert [p.name for p in tmp_path.iterdir()] == ["results"]


def _write_then_fail(out, text):
    with staged_directory(out) as stage:
        (stage / "report.md").write_text(text)
        raise RuntimeError("boom")


def test_failure_leaves_nothing(tmp_path):
    out = tmp_path / "results"
    with pytest.raises(RuntimeError, match="boom"):
        _write_then_fail(out, "half\n")
    assert list(tmp_path.iterdir()) == []


def test_existing_directory_is_updated_and_kept_on_failure(tmp_path):
    out = tmp_path / "results"
    out.mkdir()
    (out / "report.md").write_text("old\n")
    (out / "mine.txt").write_text("keep\n")
    with pytest.raises(RuntimeError, match="boom"):
        _write_then_fail(out, "new\n")
    assert (out / "report.md").read_text() == "old\n"
    with staged_directory(out) as stage:
        (stage / "report.md").write_text("new\n")
        (stage / "figs").mkdir()
        (stage / "figs" / "f.svg").write_text("<svg/>")
    assert (out / "report.md").read_text() == "new\n"
    assert (out / "mine.txt").read_text() == "keep\n"
    assert (out / "figs" / "f.svg").exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["results"]


def test_unwritable_destination(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    # A path below a regular file cannot be created, whoever runs the tests.
    with pytest.raises(ParameterError, match="`out`"), staged_directory(blocker / "r"):
        pass
    with pytest.raises(ParameterError, match="`out`"), staged_directory(blocker):
        pass
    assert blocker.read_text() == "x"
