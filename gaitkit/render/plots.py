"""Matplotlib figures (Agg, no pyplot): gait charts, fitness curves and the paper's Figure 4.

Every function returns the image's bytes; matplotlib is imported inside them so importing this module is cheap.
"""

from gaitkit.sim.activation import LEG_COUNT, LEG_LABELS

__all__ = ["FORMATS", "fitness_chart", "gait_chart", "gait_figure", "generations_chart", "scatter_chart"]

FORMATS = ("png", "svg")
_STANCE_COLOUR = "#2b6cb0"
_SWING_COLOUR = "#edf2f7"


def _figure(width, height):
    from matplotlib.figure import Figure

    return Figure(figsize=(width, height), dpi=100, layout="constrained")


def _encode(figure, fmt):
    """The figure as PNG or SVG bytes, without timestamps so the same figure gives the same bytes."""
    import io

    import matplotlib

    if fmt not in FORMATS:
        raise ValueError(f"format must be one of {FORMATS}, got {fmt!r}")
    buffer = io.BytesIO()
    metadata = {"Date": None} if fmt == "svg" else {"Software": None}
    with matplotlib.rc_context({"svg.hashsalt": "gaitkit", "svg.fonttype": "path"}):
        figure.savefig(buffer, format=fmt, metadata=metadata)
    return buffer.getvalue()


def gait_chart(analysis, title, fmt="png", cycles=2):
    """:func:`gait_figure` as PNG or SVG bytes."""
    return _encode(gait_figure(analysis, title, cycles), fmt)


def gait_figure(analysis, title, cycles=2):
    """Stance bars per leg over ``cycles`` steady-state cycles, with a legend; ``title`` on top (a matplotlib
    ``Figure``, not attached to pyplot)."""
    from matplotlib.patches import Patch

    figure = _figure(8, 3.2)
    axes = figure.add_subplot()
    span = analysis.period * cycles
    for row, leg in enumerate(range(LEG_COUNT)):
        y = LEG_COUNT - 1 - row
        axes.broken_barh([(0, span)], (y - 0.4, 0.8), facecolors=_SWING_COLOUR, edgecolor="#a0aec0", linewidth=0.5)
        bars = [(c * analysis.period + t, 1) for c in range(cycles) for t in range(analysis.period)
                if analysis.stance[leg][t]]
        axes.broken_barh(bars, (y - 0.4, 0.8), facecolors=_STANCE_COLOUR)
    for c in range(1, cycles):
        axes.axvline(c * analysis.period, color="#e53e3e", linewidth=1, linestyle="--")
    axes.set_yticks(range(LEG_COUNT), [f"{leg} {LEG_LABELS[leg]}" for leg in reversed(range(LEG_COUNT))])
    axes.set_xlim(0, span)
    axes.set_ylim(-0.6, LEG_COUNT - 0.4)
    axes.set_xlabel(f"activation (steady-state cycle of {analysis.period}, shown {cycles} times)")
    axes.set_title(title, fontsize=10)
    axes.legend(handles=[Patch(color=_STANCE_COLOUR, label="stance"),
                         Patch(facecolor=_SWING_COLOUR, edgecolor="#a0aec0", label="swing")],
                loc="upper left", bbox_to_anchor=(1.0, 1.0), frameon=False)
    return figure


def fitness_chart(runs, fmt="png"):
    """Best fitness (top) and mean fitness (bottom) over generations; ``runs`` is [(label, generations, best, mean)],
    fitness in the model's subunits (drawn as centimetres in the 100 fitness activations)."""
    from gaitkit.sim.model import subunits_to_cm

    figure = _figure(8, 6)
    top, bottom = figure.subplots(2, 1, sharex=True)
    for (label, generations, best, mean), colour in zip(runs, _colours(len(runs)), strict=True):
        top.plot(generations, [subunits_to_cm(f) for f in best], color=colour, linewidth=1.5, label=label)
        bottom.plot(generations, [subunits_to_cm(f) for f in mean], color=colour, linewidth=0.8, label=label)
    top.set_title("Best and mean fitness per population", fontsize=10)
    top.set_ylabel("best: cm in 100 activations")
    bottom.set_ylabel("mean: cm in 100 activations")
    bottom.set_xlabel("generation")
    for axes in (top, bottom):
        axes.grid(alpha=0.3)
    top.legend(fontsize=7, loc="lower right")
    return _encode(figure, fmt)


def generations_chart(snapshots, mean, per_run, physics=None, fmt="png"):
    """The paper's Figure 4: distance in 300 activations at the snapshot generations, averaged over the runs.

    ``mean`` holds one value per snapshot; ``per_run`` is [(label, values)] drawn as faint points (``None`` for
    a missing one); ``physics``, if given, is a second mean curve (the physics stand-in's distances).
    """
    figure = _figure(6, 4)
    axes = figure.add_subplot()
    positions = range(len(snapshots))
    for index, ((label, values), colour) in enumerate(zip(per_run, _colours(len(per_run)), strict=True)):
        # Populations side by side around each generation, so equal distances do not hide one another.
        offset = 0.05 * (index - (len(per_run) - 1) / 2)
        points = [(x + offset, v) for x, v in zip(positions, values, strict=True) if v is not None]
        axes.plot([p[0] for p in points], [p[1] for p in points], "o", color=colour, alpha=0.5, markersize=4,
                  label=label)
    axes.plot(list(positions), mean, "s-", color="black", linewidth=2, label="model, mean")
    if physics is not None:
        axes.plot(list(positions), physics, "D-", color="#dd6b20", linewidth=2, label="physics, mean")
    axes.set_xticks(list(positions), [str(g) for g in snapshots])
    axes.set_xlabel("generations completed")
    axes.set_ylabel("cm moved in 300 activations")
    axes.set_title(f"Average performance of {len(per_run)} population(s) (paper's Figure 4)", fontsize=10)
    axes.grid(alpha=0.3)
    axes.legend(fontsize=7)
    return _encode(figure, fmt)


def scatter_chart(points, correlation, fmt="png"):
    """The paper's Figure 5: model against physics distance, one point per recorded gait; ``points`` is
    [(label, model_cm, physics_cm)], coloured by label."""
    figure = _figure(5, 5)
    axes = figure.add_subplot()
    labels = sorted({label for label, _, _ in points})
    for label, colour in zip(labels, _colours(len(labels)), strict=True):
        # Converged populations record one gait at many snapshots: equal points are drawn once, their area
        # growing with how many they are, and the count written beside them, so that none hides another.
        counts = {}
        for lab, m, p in points:
            if lab == label:
                counts[round(m, 1), round(p, 1)] = counts.get((round(m, 1), round(p, 1)), 0) + 1
        xs, ys = [m for m, _ in counts], [p for _, p in counts]
        axes.scatter(xs, ys, s=[30 * n for n in counts.values()], color=colour, alpha=0.6, label=label)
        for (m, p), n in counts.items():
            if n > 1:
                axes.annotate(f"x{n}", (m, p), textcoords="offset points", xytext=(6, 4), fontsize=7)
    values = [v for _, m, p in points for v in (m, p)]
    low, high = min(values), max(values)
    axes.plot([low, high], [low, high], color="#a0aec0", linewidth=1, linestyle=":", label="equal")
    axes.set_xlabel("model: cm in 300 activations")
    axes.set_ylabel("physics: cm in 300 activations")
    axes.set_title("Distance, model vs physics" + ("" if correlation is None else f" (r = {correlation:.2f})"),
                   fontsize=10)
    axes.grid(alpha=0.3)
    axes.legend(fontsize=7)
    return _encode(figure, fmt)


def anytime_chart(rounds, fmt="png", activations=100):
    """Anytime learning over a run (``rounds``: best.json's ``anytime.rounds``): the model's mean distance error
    on each round's gaits before its refit (out of sample) and after (top), and each tested gait's distance on
    the true robot beside the model's prediction for it (bottom), against the generation."""
    figure = _figure(8, 6)
    top, bottom = figure.subplots(2, 1, sharex=True)
    tested = [r for r in rounds if r["walks"]]
    generations = [r["generation"] for r in tested]
    top.plot(generations, [r["model_error_cm"] for r in tested], "o-", color="#c53030", label="before its refit")
    top.plot(generations, [r["refit_error_cm"] for r in tested], "s--", color="#2b6cb0", label="after it")
    top.set_ylabel("mean |model - true| cm")
    top.set_title("The model's error on the gaits each test walked", fontsize=10)
    for key, marker, colour, label in (("measured", "o", "#2f855a", "true robot"),
                                       ("predicted", "x", "#718096", "model, before the refit")):
        xs = [r["generation"] for r in tested for _ in r["walks"]]
        ys = [w[key][0] for r in tested for w in r["walks"]]
        bottom.plot(xs, ys, marker, color=colour, alpha=0.7, label=label)
    bottom.set_ylabel(f"cm in {activations} activations")
    bottom.set_xlabel("generation")
    bottom.set_title("Each tested gait", fontsize=10)
    for axes in (top, bottom):
        axes.grid(alpha=0.3)
        axes.legend(fontsize=7)
    return _encode(figure, fmt)


def _colours(count):
    from matplotlib import colormaps

    cmap = colormaps["tab10"]
    return [cmap(i % 10) for i in range(count)]
