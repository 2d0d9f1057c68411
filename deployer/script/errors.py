"""ScriptError: a syntax or runtime error in a deployment script, with its position."""
from __future__ import annotations

from deployer.core.errors import DeployerError


class ScriptError(DeployerError):
    """An error in a script, located at ``filename:line:column`` (both 1-based).

    ``str()`` gives the position and message, then the offending source line with a
    caret under the column, then one line per ``runScript`` the failing script was run
    from (innermost first).
    """

    def __init__(self, message: str, filename: str = "<string>", line: int = 1,
                 column: int = 1, source_line: str = "") -> None:
        super().__init__(message)
        self.message = message
        self.filename = filename
        self.line = line
        self.column = column
        self.source_line = source_line
        #: (filename, line, column) of each ``runScript(...)`` call that led here.
        self.included_from: list[tuple[str, int, int]] = []

    @property
    def location(self) -> str:
        """``file:line:column``."""
        return f"{self.filename}:{self.line}:{self.column}"

    def __str__(self) -> str:
        out = f"{self.location}: {self.message}"
        if self.source_line:
            # keep tabs in the caret's prefix so the caret lines up however tabs render
            prefix = "".join("\t" if c == "\t" else " " for c in self.source_line[: self.column - 1])
            out += f"\n    {self.source_line}\n    {prefix}^"
        for filename, line, column in self.included_from:
            out += f"\n  in the script run from {filename}:{line}:{column}"
        return out

    def __reduce__(self):  # keep the position when pickled (multiprocessing, pytest-xdist)
        return (_rebuild, (self.message, self.filename, self.line, self.column,
                           self.source_line, self.included_from))


class Source:
    """A script's name and text, to build errors that quote the offending line."""

    def __init__(self, filename: str, text: str) -> None:
        self.filename = filename
        self.text = text
        # split on "\n" only: the lexer counts lines the same way
        self.lines = [ln.rstrip("\r") for ln in text.split("\n")]

    def line_text(self, line: int) -> str:
        """The text of 1-based ``line`` without its newline ('' past the end)."""
        return self.lines[line - 1] if 1 <= line <= len(self.lines) else ""

    def error(self, message: str, line: int, column: int) -> ScriptError:
        """A ScriptError at ``line:column`` of this source."""
        return ScriptError(message, self.filename, line, column, self.line_text(line))


def _rebuild(message: str, filename: str, line: int, column: int, source_line: str,
             included_from: list[tuple[str, int, int]]) -> ScriptError:
    err = ScriptError(message, filename, line, column, source_line)
    err.included_from = list(included_from)
    return err
