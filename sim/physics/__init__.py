"""The physics stand-in for the actual robot: a MuJoCo model generated from the robot TOML.

``sim.physics.mjcf`` writes the model as text without importing mujoco; ``sim.physics.simulate`` and
``sim.physics.compare`` import it when called, so ``import sim`` stays light. ``docs/physics.md`` describes
the model.
"""
