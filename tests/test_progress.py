"""granucoh.core.progress: a bar on a terminal only, the items unchanged either way."""

import io

from granucoh.core import progress


class _Terminal(io.StringIO):
    def isatty(self):
        return True


def test_steps_without_a_terminal_is_silent(monkeypatch):
    err = io.StringIO()
    monkeypatch.setattr("sys.stderr", err)
    assert list(progress.steps([3, 1, 2], "x", "item")) == [3, 1, 2]
    assert progress.bar("x", "item") is None and err.getvalue() == ""


def test_steps_on_a_terminal_draws_and_can_be_turned_off(monkeypatch):
    err = _Terminal()
    monkeypatch.setattr("sys.stderr", err)
    assert list(progress.steps(["a", "b"], "bench", "section")) == ["a", "b"]
    assert "bench" in err.getvalue()
    err.truncate(0)
    err.seek(0)
    assert list(progress.steps(["a"], "bench", "section", off=True)) == ["a"]
    assert err.getvalue() == ""
