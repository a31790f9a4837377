"""The golden trace: each PWM frame's twelve pulse widths, as the scalar model predicts them.

Timing (the HDL keeps to it cycle for cycle): activation ``k`` is held during frames ``F*k .. F*k + F-1``
(``F = FRAMES_PER_ACTIVATION``, frame 0 starts when the controller leaves reset). The servo bank applies
it in the dead time of its first frame, after every pulse of that frame has ended, so its positions show
one frame later, in frames ``F*k + 1 .. F*k + F``. Frame 0 shows the start posture.
"""

from dataclasses import dataclass

from .model import initial_state, simulate
from .servo import FRAMES_PER_ACTIVATION

__all__ = ["FRAME_LATENCY", "Trace", "frame_activation", "frame_count", "golden_trace"]

#: Frames between the start of an activation and the first frame that shows its positions.
FRAME_LATENCY = 1


def frame_activation(frame, frames_per_activation=FRAMES_PER_ACTIVATION):
    """Index of the activation whose positions ``frame`` shows, or ``None`` for the start posture."""
    if frame < FRAME_LATENCY:
        return None
    return (frame - FRAME_LATENCY) // frames_per_activation


def frame_count(activations, frames_per_activation=FRAMES_PER_ACTIVATION):
    """Frames up to and including the last one that shows the ``activations``-th activation."""
    return FRAME_LATENCY + activations * frames_per_activation


@dataclass(frozen=True)
class Trace:
    """The predicted pulse widths (steps) per frame and servo, and what produced them."""

    activations: tuple      #: the activations played, in order
    widths: tuple           #: one 12-tuple of widths (steps) per frame
    step_us: object         #: the step as an exact Fraction of a microsecond

    def widths_us(self):
        """The same widths in microseconds (floats)."""
        return [[float(w * self.step_us) for w in frame] for frame in self.widths]


def golden_trace(robot, plan, activations):
    """The :class:`Trace` for ``activations`` played from reset on ``robot`` under ``plan``
    (a :class:`sim.servo.ServoPlan` of the same robot): :func:`frame_count` frames."""
    activations = tuple(int(a) for a in activations)
    states = [initial_state(robot)] + [s.state for s in simulate(robot, activations)]
    per_state = [plan.widths(state) for state in states]
    frames = []
    for frame in range(frame_count(len(activations), plan.frames_per_activation)):
        index = frame_activation(frame, plan.frames_per_activation)
        frames.append(per_state[0 if index is None else index + 1])
    return Trace(activations, tuple(frames), plan.step_us)
