"""Checking a simulated :class:`hdl.top.GaitController` against the golden trace and the compiler's player."""

from dataclasses import dataclass

from gaitkit.gait_compiler import RomImage, play
from gaitkit.sim.errors import MismatchError
from gaitkit.sim.servo import SERVO_COUNT
from gaitkit.sim.trace import frame_count, golden_trace

from .harness import simulate_controller

__all__ = ["Verification", "compare", "verify"]

_AXES = ("vertical", "horizontal")


@dataclass(frozen=True)
class Verification:
    """A passed check: how much was simulated and what was expected."""

    frames: int
    cycles: int
    played: tuple       #: the activations played
    trace: object       #: the :class:`sim.trace.Trace` the HDL matched


def compare(measurement, trace, plan, played):
    """Raise :class:`sim.errors.MismatchError` at the first frame (then servo) where ``measurement``
    (a :class:`hdl.harness.Measurement`) differs from ``trace``: a pulse width, the frame period, or
    (with debug outputs) the activation being held against ``played``."""
    cycles = plan.cycles_per_step
    for frame, (measured, expected) in enumerate(zip(measurement.widths, trace.widths, strict=True)):
        for servo in range(SERVO_COUNT):
            if measured[servo] != expected[servo] * cycles:
                leg, axis = divmod(servo, 2)
                raise MismatchError(
                    f"frame {frame}, servo {servo} (leg {leg} {_AXES[axis]}): HDL pulse {measured[servo]} cycles "
                    f"({measured[servo] / cycles:g} steps), model {expected[servo]} steps "
                    f"({float(expected[servo] * plan.step_us):g} us)")
        if frame < len(measurement.periods) and measurement.periods[frame] != plan.frame_cycles:
            raise MismatchError(f"frame {frame}: HDL frame period {measurement.periods[frame]} cycles, "
                                f"expected {plan.frame_cycles}")
        if measurement.activations and frame < len(played) * plan.frames_per_activation:
            want = played[frame // plan.frames_per_activation]
            if measurement.activations[frame] != want:
                raise MismatchError(f"frame {frame}: HDL holds activation 0x{measurement.activations[frame]:03X}, "
                                    f"the player says 0x{want:03X}")


def verify(controller, activations, *, vcd=None, gtkw=None):
    """Simulate ``controller`` for ``activations`` activations and :func:`compare` every frame;
    a :class:`Verification` if all agree. Needs a controller built from a :class:`RomImage`."""
    if not isinstance(controller.image, RomImage):
        raise TypeError(f"verify needs a controller built from a gait_compiler.RomImage, got {controller.image!r}")
    played = tuple(play(controller.image, activations))
    trace = golden_trace(controller.robot, controller.plan, played)
    frames = frame_count(activations, controller.plan.frames_per_activation)
    measurement = simulate_controller(controller, frames, vcd=vcd, gtkw=gtkw)
    compare(measurement, trace, controller.plan, played)
    return Verification(frames, measurement.cycles, played, trace)
