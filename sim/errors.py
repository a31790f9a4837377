"""The exception classes every gaitkit package shares, so the CLI maps each to an exit code once."""

__all__ = ["DeviceError", "InputError", "MismatchError", "ToolchainError", "shown"]


def shown(value, limit=60):
    """``repr(value)`` for the end of a message, at most ``limit`` characters: an integer too long to print
    (``str`` refuses more than 4300 digits) is described by its size, a long string or list is cut."""
    if isinstance(value, int) and not isinstance(value, bool) and abs(value) >= 10 ** 30:
        return f"{'-' if value < 0 else ''}an integer of about {int(abs(value).bit_length() * 0.30103) + 1} digits"
    if isinstance(value, list):
        text = "[" + ", ".join(shown(v, limit) for v in value[:8]) + (", ...]" if len(value) > 8 else "]")
    elif isinstance(value, dict):
        text = "{...}" if value else "{}"
    else:
        text = repr(value)
    return text if len(text) <= limit else text[:limit - 3] + "..."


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
        # One line even when a file name, key or value holds a line break: shown escaped.
        text = ": ".join(str(part) for part in [*parts, self.problem])
        return text.replace("\r", "\\r").replace("\n", "\\n")


class MismatchError(Exception):
    """Two implementations that must agree did not (e.g. the HDL against the golden model)."""


class ToolchainError(RuntimeError):
    """An external tool (Yosys, nextpnr, a C++ compiler, a programmer) is missing or failed; the message
    says which and how to fix it."""


class DeviceError(RuntimeError):
    """A board on a serial line did not answer, kept answering garbage, or refused a frame (NAK), or a true robot
    (anytime learning's walker) returned walks that cannot be measurements; the message names the port or
    the walk and what happened."""
