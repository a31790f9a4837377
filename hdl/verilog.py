"""Verilog for synthesis: the top module's name, the conversion, and the Verilator lint flags it passes."""

from amaranth.back import verilog

__all__ = ["TOP_NAME", "VERILATOR_LINT_FLAGS", "to_verilog"]

TOP_NAME = "gait_top"
#: Amaranth's output widens and narrows implicitly; everything else lints clean.
VERILATOR_LINT_FLAGS = ("--lint-only", "-Wno-WIDTH")


def to_verilog(controller, provenance=None):
    """``controller`` (a :class:`hdl.top.GaitController`) as Verilog text, module :data:`TOP_NAME`, with
    a header comment recording ``provenance`` (a dict of names to values) and the clock plan."""
    plan = controller.plan
    lines = [f"// gaitkit gait controller: module {TOP_NAME}, clock {plan.clock_hz} Hz, "
             f"{float(plan.step_us):g} us pulse steps, {plan.frame_steps}-step frames"]
    # A value (a file name, say) may hold a line break: escaped, it cannot end the comment and add Verilog.
    lines += [f"// {key}: {value!s}".replace("\r", "\\r").replace("\n", "\\n")
              for key, value in (provenance or {}).items()]
    return "\n".join(lines) + "\n" + verilog.convert(controller, name=TOP_NAME)
