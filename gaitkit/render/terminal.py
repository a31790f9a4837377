"""The terminal gait diagram and metrics of a :class:`sim.analysis.GaitAnalysis`."""

from gaitkit.sim.activation import LEG_COUNT, LEG_LABELS

from . import verdicts

__all__ = ["STANCE_MARK", "SWING_MARK", "diagram", "metrics"]

STANCE_MARK = "#"
SWING_MARK = "."
#: Activations per line of the diagram; longer cycles wrap into blocks.
WIDTH = 60


def diagram(analysis, width=WIDTH):
    """Lines of the gait diagram: one row per leg over the analysed cycle, with a ruler and a legend."""
    lines = []
    for begin in range(0, analysis.period, width):
        end = min(begin + width, analysis.period)
        ruler = "".join(str(t // 10 % 10) if t % 10 == 0 else " " for t in range(begin, end))
        units = "".join(str(t % 10) for t in range(begin, end))
        lines.append(f"{'activation':>10}  {ruler}")
        lines.append(f"{'':>10}  {units}")
        for leg in range(LEG_COUNT):
            row = "".join(STANCE_MARK if analysis.stance[leg][t] else SWING_MARK for t in range(begin, end))
            lines.append(f"{f'leg {leg} {LEG_LABELS[leg]}':>10}  {row}")
        counts = "".join(str(analysis.legs_in_stance[t]) for t in range(begin, end))
        lines.append(f"{'in stance':>10}  {counts}")
    lines.append(f"legend: {STANCE_MARK} stance (foot on the ground)   {SWING_MARK} swing (foot in the air)   "
                 "columns: activations of one steady-state cycle")
    return lines


def metrics(analysis):
    """Lines of the metrics and both tripod verdicts, the gait class with its evidence."""
    a = analysis
    lines = [f"steady-state cycle: activations {a.start}..{a.start + a.period - 1} of the played sequence "
             f"({a.period} activations, periodic after {a.settle_cycles} cycle repetition(s))"]
    if a.strides:
        lines.append(f"stride period: {a.stride_period:g} activations ({a.strides} stride(s) per cycle)")
    else:
        lines.append("stride period: none (no leg changes between stance and swing)")
    lines.append(f"{'leg':8}  {'duty':>5}  {'phase':>5}")
    for leg in range(LEG_COUNT):
        phase = "-" if a.phase[leg] is None else f"{a.phase[leg]:.2f}"
        lines.append(f"{f'{leg} {LEG_LABELS[leg]}':8}  {a.duty[leg]:>5.2f}  {phase:>5}")
    lines.append(f"min legs in stance: {a.min_legs_in_stance}")
    if a.min_margin_mm is None:
        lines.append("static stability margin: undefined (the body lies on its belly throughout)")
    else:
        lines.append(f"static stability margin: min {a.min_margin_mm:.1f} mm at activation {a.min_margin_at} of "
                     f"the cycle ({'inside' if a.min_margin_mm >= 0 else 'OUTSIDE'} the support polygon); "
                     f"belly down in {a.belly_down} activation(s)")
    lines.append(f"distance: {a.distance_cm:.2f} cm in 300 activations ({a.cycle_distance_cm:.2f} cm per cycle)")
    lines.append(verdicts.in_nature(a.tripod_in_nature))
    lines.append(verdicts.gait_class(a.classification))
    lines.extend(f"  - {line}" for line in a.evidence)
    return lines
