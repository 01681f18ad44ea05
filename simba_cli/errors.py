"""Typed errors raised by the library; only the CLI turns them into messages and exit codes."""

from __future__ import annotations


class SimbaError(Exception):
    """Base of every error simba raises on purpose (bad input, failed checks)."""


class SpecError(SimbaError):
    """A problem file (or plan file) is malformed: names the file, the field path and what is wrong."""

    def __init__(
        self,
        message: str,
        *,
        file: str | None = None,
        field: str | None = None,
        problems: list[tuple[str, str]] | None = None,
    ):
        self.file = file
        self.field = field
        self.reason = message
        self.problems = problems or [(field or "", message)]
        super().__init__(self._render())

    def _render(self) -> str:
        lines = []
        for field, reason in self.problems:
            head = ": ".join(part for part in (self.file, field) if part)
            lines.append(f"{head}: {reason}" if head else reason)
        return "\n".join(lines)


class FormulaError(SimbaError):
    """An LTLf formula does not parse or names an unknown proposition; carries the column and a caret line."""

    def __init__(
        self,
        message: str,
        *,
        formula: str = "",
        position: int | None = None,
        file: str | None = None,
        field: str | None = None,
    ):
        self.reason = message
        self.formula = formula
        self.position = position
        self.file = file
        self.field = field
        super().__init__(self._render())

    def _render(self) -> str:
        head = ": ".join(part for part in (self.file, self.field) if part)
        text = f"{head}: {self.reason}" if head else self.reason
        if self.formula and self.position is not None:
            shown, caret = _window(self.formula, self.position)
            text += f"\n  {shown}\n  {' ' * caret}^"
        return text


def _window(formula: str, position: int, width: int = 100) -> tuple[str, int]:
    """The formula cut to at most about `width` characters around `position` (with ... where cut), and the
    caret's column in it: a long formula is not echoed whole."""
    if len(formula) <= width:
        return formula, position
    start = max(0, min(position - width // 2, len(formula) - width))
    end = start + width
    head, tail = ("..." if start > 0 else ""), ("..." if end < len(formula) else "")
    return head + formula[start:end] + tail, position - start + len(head)


class PlanningError(SimbaError):
    """The planner could not run as asked (not: no plan found, which is a result, not an error)."""


class CheckError(SimbaError):
    """A plan failed its independent check (re-propagation, relabelling, DFA run)."""


class Terminated(KeyboardInterrupt):
    """SIGTERM arrived: raised by the CLI's signal handler and handled like Ctrl-C (KeyboardInterrupt), so every
    cleanup that runs on an interrupt runs on a termination too; the CLI exits 143 instead of 130."""
