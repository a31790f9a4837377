"""A sweep's figures: the tripod rate per group of runs and the distribution of their distances."""

from .plots import _colours, _encode, _figure

__all__ = ["distance_chart", "tripod_chart"]


def tripod_chart(groups, fmt="png"):
    """Bars: the share of each group's finished runs whose best gait is a tripod in nature; ``groups`` is
    [(label, tripods, finished)], the counts written on the bars."""
    figure = _figure(max(4, 1 + 0.9 * len(groups)), 3.5)
    axes = figure.add_subplot()
    labels = [label for label, _, _ in groups]
    rates = [100 * t / n if n else 0 for _, t, n in groups]
    axes.bar(range(len(groups)), rates, color=_colours(len(groups)))
    for x, (_, tripods, finished) in enumerate(groups):
        axes.text(x, 2, f"{tripods}/{finished}", ha="center", fontsize=8)
    axes.set_xticks(range(len(groups)), labels, rotation=20, ha="right", fontsize=8)
    axes.set_ylim(0, 105)
    axes.set_ylabel("% tripod in nature")
    axes.set_title("Tripods in nature per setting", fontsize=10)
    axes.grid(alpha=0.3, axis="y")
    return _encode(figure, fmt)


def distance_chart(groups, fmt="png"):
    """A box per group with every run's distance as a point; ``groups`` is [(label, distances in cm)]."""
    figure = _figure(max(4, 1 + 0.9 * len(groups)), 4)
    axes = figure.add_subplot()
    shown = [(label, values) for label, values in groups if values]
    axes.boxplot([values for _, values in shown], positions=range(len(shown)), widths=0.5, showfliers=False)
    for x, ((_, values), colour) in enumerate(zip(shown, _colours(len(shown)), strict=True)):
        # Runs spread sideways by rank, so equal distances (converged runs) stay visible as a column.
        spread = [x + 0.25 * ((i / max(len(values) - 1, 1)) - 0.5) for i in range(len(values))]
        axes.plot(spread, sorted(values), "o", color=colour, alpha=0.6, markersize=4)
    axes.set_xticks(range(len(shown)), [label for label, _ in shown], rotation=20, ha="right", fontsize=8)
    axes.set_ylabel("best gait: cm in 300 activations")
    axes.set_title("Distance of each run's best gait, per setting", fontsize=10)
    axes.grid(alpha=0.3, axis="y")
    return _encode(figure, fmt)
