"""Full-rate verification: the CXXRTL pulse trace of the controller against the golden per-frame trace.

The pulses are measured by :mod:`hdl.cxxrtl` (simulated until the controller's state repeats at a frame boundary,
the rest proven by the repetition) and compared by :func:`hdl.pulses.compare`, the comparison
``gaitkit hdl-sim`` (:mod:`hdl.verify`) makes too, in the same words.
"""

from .pulses import FrameTiming, compare

__all__ = ["MARGIN_CYCLES", "verify_full_rate"]

#: Cycles simulated past the last compared frame, so that its pulses have surely ended.
MARGIN_CYCLES = 1000


def verify_full_rate(robot, sequence, activations, work_dir, clock_hz=12_000_000, *, rle=False,
                     source="<sequence>", cache=True, loader=None, skip=True, notice=None, progress=None):
    """Play ``activations`` activations of ``sequence`` (a :class:`sim.sequence.ActivationSequence`,
    compiled to a ROM image, run-length with ``rle``; ``source`` names it in errors) on a
    :class:`hdl.top.GaitController` for ``robot`` at ``clock_hz`` in CXXRTL (built in ``work_dir``) and
    compare every frame with :func:`sim.trace.golden_trace` (the model's own expansion of ``sequence``), and
    the activation held in each frame with :func:`gait_compiler.play` (the image's). The Verilog simulated is
    :func:`hdl.verilog.to_verilog`'s, the text ``gaitkit verilog`` writes and ``gaitkit build`` synthesises.

    Returns ``(Verification, CxxrtlSimulator)`` (see :mod:`hdl.pulses`); raises
    :class:`sim.errors.MismatchError` on the first difference. ``cache``: take a simulator compiled before
    from the same Verilog from :mod:`hdl.simcache` (and store a new one there). ``loader``: with the download
    line (its receive pin held idle), as ``gaitkit build`` builds it by default; None (the default): whenever
    ``clock_hz`` can carry the line's 115200 baud (at the boards' 12 MHz, so the text verified is the text built).
    ``skip`` (the default): stop simulating at the first frame whose complete state repeats an earlier frame's,
    and take the rest from the repetition (:meth:`hdl.cxxrtl.CxxrtlSimulator.run`; the result is the same as
    simulating every cycle, which ``skip=False`` does; ``Verification.proven_frames`` counts the frames taken).
    """
    from gaitkit.gait_compiler import compile_sequence, play
    from gaitkit.sim.trace import frame_count, golden_trace

    from .cxxrtl import compile_simulator
    from .top import GaitController
    from .verilog import TOP_NAME, to_verilog

    image = compile_sequence(sequence, rle=rle, source=source)
    if loader is None:
        from .uart import DEFAULT_BAUD, divisor

        try:
            divisor(clock_hz, DEFAULT_BAUD)
            loader = True
        except ValueError:
            loader = False
    controller = GaitController(robot, image, clock_hz, debug=True, loader=loader)
    plan = controller.plan
    trace = golden_trace(robot, plan, sequence.activations(activations))
    frames = frame_count(activations, plan.frames_per_activation)
    simulator = compile_simulator(controller, work_dir, TOP_NAME, to_verilog(controller), cache=cache, notice=notice)
    pulses = simulator.run(frames * plan.frame_cycles + MARGIN_CYCLES, frame_cycles=plan.frame_cycles if skip else 0,
                           progress=progress)
    result = compare(pulses, trace.widths[:frames], FrameTiming.of(controller), tuple(play(image, activations)))
    return result, simulator
