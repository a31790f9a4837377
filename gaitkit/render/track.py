"""The top view of a walk in physics (a :class:`sim.physics.track.Track`): a path chart and a GIF animation.

Both draw in the start frame (x along the settled heading, y to the robot's left, cm), with equal axis scales,
so that a curve looks as curved as it is: a gait that walks in a 34-degree arc shows it.
"""

import math

from gaitkit.sim.activation import LEG_COUNT, LEG_LABELS
from gaitkit.sim.robot import ACTIVATION_MS

from .plots import _colours, _encode, _figure

__all__ = ["frames_gif", "track_animation", "track_chart", "track_figure"]

#: Heading marks along the path, one per this many activations.
_MARK_EVERY = 10


def _samples_per_activation(track):
    return round(ACTIVATION_MS / track.every_ms)


def track_chart(track, title, fmt="png"):
    """:func:`track_figure` as PNG or SVG bytes."""
    return _encode(track_figure(track, title), fmt)


def track_figure(track, title):
    """The body's path (heading marks every 10 activations) over the feet's footprints (where each foot stood),
    as a matplotlib ``Figure``."""
    figure = _figure(6, 5)
    axes = figure.add_subplot()
    for leg, colour in zip(range(LEG_COUNT), _colours(LEG_COUNT), strict=True):
        down = track.contact[:, leg]
        axes.plot(track.feet_cm[down, leg, 0], track.feet_cm[down, leg, 1], ".", color=colour, alpha=0.15,
                  markersize=3)
    axes.plot(track.body_cm[:, 0], track.body_cm[:, 1], color="black", linewidth=1.5, label="body origin")
    per = _samples_per_activation(track)
    marks = range(0, len(track.times_s), per * _MARK_EVERY)
    length = max(2.0, 0.04 * max(1.0, float(abs(track.body_cm).max())))
    for k in marks:
        x, y = track.body_cm[k]
        angle = math.radians(track.heading_deg[k])
        axes.annotate("", (x + length * math.cos(angle), y + length * math.sin(angle)), (x, y),
                      arrowprops={"arrowstyle": "->", "color": "#c05621", "linewidth": 1})
    axes.plot(*track.body_cm[0], "o", color="#2f855a", label="start")
    axes.plot(*track.body_cm[-1], "s", color="#c53030", label="end")
    end_x, end_y = track.body_cm[-1]
    axes.set_title(f"{title}\n{track.activations} activations: {end_x:.1f} cm ahead, {end_y:+.1f} cm left, "
                   f"turned {track.heading_deg[-1]:+.1f} deg", fontsize=9)
    axes.set_xlabel("cm along the starting heading")
    axes.set_ylabel("cm to the left")
    axes.set_aspect("equal", adjustable="datalim")
    axes.grid(alpha=0.3)
    axes.legend(fontsize=7, loc="best")
    return figure


def track_animation(track, title, fps=10):
    """The walk as GIF bytes: one frame per activation, at ``fps`` frames a second (10: real time), the feet as
    dots (filled while they touch the floor) joined around the body, and the body origin's trail."""
    import tempfile
    from pathlib import Path

    from matplotlib.animation import FuncAnimation, PillowWriter

    figure = _figure(5, 5)
    axes = figure.add_subplot()
    per = _samples_per_activation(track)
    frames = list(range(0, len(track.times_s), per))
    everything = track.feet_cm.reshape(-1, 2)
    margin = 5.0
    axes.set_xlim(everything[:, 0].min() - margin, everything[:, 0].max() + margin)
    axes.set_ylim(everything[:, 1].min() - margin, everything[:, 1].max() + margin)
    axes.set_aspect("equal", adjustable="box")     # the limits hold every foot; the box takes the aspect
    axes.grid(alpha=0.3)
    axes.set_xlabel("cm along the starting heading")
    axes.set_ylabel("cm to the left")
    trail, = axes.plot([], [], color="black", linewidth=1)
    outline, = axes.plot([], [], color="#4a5568", linewidth=1.5)
    colours = _colours(LEG_COUNT)
    feet = [axes.plot([], [], "o", color=colours[leg], markersize=7, label=LEG_LABELS[leg])[0]
            for leg in range(LEG_COUNT)]
    axes.legend(fontsize=7, loc="upper left", title="feet (filled: on the floor)", title_fontsize=7)
    label = axes.set_title(title, fontsize=9)
    # Legs in order around the body: R1 R2 R3 L3 L2 L1.
    around = [0, 2, 4, 5, 3, 1]

    def draw(k):
        trail.set_data(track.body_cm[:k + 1, 0], track.body_cm[:k + 1, 1])
        ring = [*around, around[0]]
        outline.set_data(track.feet_cm[k, ring, 0], track.feet_cm[k, ring, 1])
        for leg, dot in enumerate(feet):
            dot.set_data([track.feet_cm[k, leg, 0]], [track.feet_cm[k, leg, 1]])
            dot.set_markerfacecolor(colours[leg] if track.contact[k, leg] else "white")
        label.set_text(f"{title}\nactivation {k // per} of {track.activations}: t = {track.times_s[k]:.1f} s")
        return [trail, outline, label, *feet]

    animation = FuncAnimation(figure, draw, frames=frames, blit=False)
    with tempfile.TemporaryDirectory(prefix="gaitkit-gif-") as folder:
        # Pillow writes to a file name; the caller writes the bytes atomically where they belong.
        target = Path(folder) / "walk.gif"
        animation.save(str(target), writer=PillowWriter(fps=fps))
        return target.read_bytes()


def frames_gif(frames, fps=10):
    """RGB frames (height x width x 3 arrays) as looping GIF bytes, ``fps`` frames a second."""
    import io

    from PIL import Image

    images = [Image.fromarray(frame) for frame in frames]
    buffer = io.BytesIO()
    images[0].save(buffer, format="GIF", save_all=True, append_images=images[1:], duration=round(1000 / fps),
                   loop=0)
    return buffer.getvalue()
