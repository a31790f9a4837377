"""The physics stand-in for the actual robot: a MuJoCo model generated from the robot TOML.

``sim.physics.mjcf`` writes the model as text without importing mujoco; ``sim.physics.simulate`` and
``sim.physics.compare`` import it when called, so ``import sim`` stays light. ``docs/physics.md`` describes
the model.
"""

from .render import prefer_offscreen

# Before anything here imports mujoco, which picks its rendering backend when first imported (sim.physics.render).
prefer_offscreen()
