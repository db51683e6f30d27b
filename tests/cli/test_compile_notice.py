"""The command line's notice that a first run compiles (flexarm.cli._CompileNotice).

The notice is one line on a terminal, once per command, and nothing when the output
is redirected or outside a command: checked against a stream that says it is a
terminal and one that does not.
"""

from __future__ import annotations

import io

import pytest

from flexarm import cli


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


@pytest.mark.parametrize(
    ("stream", "armed", "lines"),
    [(_Terminal(), True, 1), (io.StringIO(), True, 0), (_Terminal(), False, 0)],
)
def test_one_line_on_a_terminal_during_a_command(
    monkeypatch: pytest.MonkeyPatch, stream: io.StringIO, armed: bool, lines: int
) -> None:
    monkeypatch.setattr("sys.stderr", stream)
    notice = cli._CompileNotice()
    notice.armed = armed
    notice("_radau_step")
    notice("kinetic_energies")  # a second compile of the same command: no line
    text = stream.getvalue()
    assert text.count("\n") == lines
    if lines:
        assert text.startswith("flexarm: compiling the kernels")


def test_the_command_line_listens_to_compiles() -> None:
    from flexarm import _jit

    assert cli._COMPILE_NOTICE in _jit._COMPILE_HOOKS
    assert not cli._COMPILE_NOTICE.armed  # armed only while main runs a command
