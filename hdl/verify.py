"""Checking a :class:`hdl.top.GaitController` in ``amaranth.sim`` (at a scaled clock) against the golden trace
and the compiler's player, with the same :func:`hdl.pulses.compare` as the full-rate check."""

from gaitkit.gait_compiler import RomImage, play
from gaitkit.sim.trace import frame_count, golden_trace

from .harness import simulate_controller
from .pulses import FrameTiming, compare

__all__ = ["verify"]


def verify(controller, activations, *, vcd=None, gtkw=None, progress=None):
    """Simulate ``controller`` for ``activations`` activations and :func:`hdl.pulses.compare` every frame
    with :func:`sim.trace.golden_trace` of the player's activations; a :class:`hdl.pulses.Verification` if
    all agree. Needs a controller built from a :class:`RomImage`. ``vcd``, ``gtkw``, ``progress``: as for
    :func:`hdl.harness.simulate_controller`."""
    if not isinstance(controller.image, RomImage):
        raise TypeError(f"verify needs a controller built from a gait_compiler.RomImage, got {controller.image!r}")
    played = tuple(play(controller.image, activations))
    trace = golden_trace(controller.robot, controller.plan, played)
    frames = frame_count(activations, controller.plan.frames_per_activation)
    pulses = simulate_controller(controller, frames, vcd=vcd, gtkw=gtkw, progress=progress)
    return compare(pulses, trace.widths, FrameTiming.of(controller), played)
