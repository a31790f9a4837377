"""The exception classes every gaitkit package shares, so the CLI maps each to an exit code once."""

__all__ = ["InputError", "MismatchError", "ToolchainError"]


class InputError(ValueError):
    """Bad user input: names the file (or other source), the field and the problem.

    ``str()`` gives the one line a user sees, e.g. ``robots/x.toml: legs[2].rate_up: must be > 0, got 0``.
    """

    def __init__(self, source, field, problem):
        self.source = str(source) if source is not None else None
        self.field = field
        self.problem = problem
        super().__init__(self.line())

    def line(self):
        """The single line shown to the user."""
        parts = [p for p in (self.source, self.field) if p]
        return ": ".join([*parts, self.problem])


class MismatchError(Exception):
    """Two implementations that must agree did not (e.g. the HDL against the golden model)."""


class ToolchainError(RuntimeError):
    """An external tool (Yosys, nextpnr, a C++ compiler, a programmer) is missing or failed; the message
    says which and how to fix it."""
