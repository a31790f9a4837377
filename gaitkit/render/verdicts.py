"""How every command words the two tripod verdicts of :mod:`gaitkit.sim.analysis`.

The paper's "tripod in nature" (the two tripods alternately support the robot) and the gait class (the phase
classifier) can disagree on one gait: a tripod whose two halves stand unequally long is a tripod in nature of
class "other". So no command prints one without the other, and all of them name the two the same way.
"""

__all__ = ["GAIT_CLASS", "IN_NATURE", "LEGEND", "both", "chart_title", "gait_class", "in_nature", "yes_no"]

IN_NATURE = "tripod in nature"
GAIT_CLASS = "gait class"
#: What the two names mean, for tables that print them without the explanations.
LEGEND = (f"{IN_NATURE} = alternating support triples (the paper's test); "
          f"{GAIT_CLASS} = by the stance phases (docs/analysis.md)")


def yes_no(verdict):
    return "yes" if verdict else "no"


def in_nature(verdict):
    """``tripod in nature: yes (alternating support triples, the paper's)``."""
    return f"{IN_NATURE}: {yes_no(verdict)} (alternating support triples, the paper's)"


def gait_class(classification):
    """``gait class: other (phases)``."""
    return f"{GAIT_CLASS}: {classification} (phases)"


def both(verdict, classification, explained=True):
    """Both verdicts, named, in one line; ``explained=False`` drops the explanations (for a table row or a
    title, beside :data:`LEGEND`)."""
    if explained:
        return f"{in_nature(verdict)}; {gait_class(classification)}"
    return f"{IN_NATURE}: {yes_no(verdict)}; {GAIT_CLASS}: {classification}"


def chart_title(name, analysis):
    """A gait chart's title: the distance and both verdicts, named."""
    return (f"{name}: {analysis.distance_cm:.1f} cm in 300 activations; "
            + both(analysis.tripod_in_nature, analysis.classification, explained=False))
