# %% [markdown]
# # gaitkit in a notebook: the whole pipeline in about twenty lines
#
# Open this file in Jupyter (jupytext reads the percent format) or run it as a script. Each step returns an
# object: in Jupyter a gait draws its stance diagram and an evolution its fitness curve. docs/api.md lists
# every call.

# %%
import gaitkit

robot = gaitkit.default_robot()                      # or gaitkit.load_robot("robots/my-robot.toml")
evolved = gaitkit.evolve(robot, seed=1)                # the paper's 64 x 2000; about a second once compiled
gait = evolved.gait                                  # displays its stance diagram in Jupyter
print(gait, f"fitness {evolved.fitness_cm:.1f} cm in 100 activations")

# %%
walk = gaitkit.simulate(gait, activations=300)       # the leg-state model
print(f"model: {walk.distance_cm:.1f} cm, drift {walk.lateral_cm:+.1f} cm, turn {walk.heading_deg:+.1f} deg")
print("tripod in nature:", gait.analysis().tripod_in_nature, "| gait class:", gait.analysis().classification)
figure = gaitkit.show(gait)                          # a matplotlib Figure: figure.savefig("gait.png")

# %%
image = gaitkit.compile_image(gait)                  # the sequencer's ROM image, with the -1 loop marker
print(f"ROM image: {image.used} words of {image.depth}")
check = gaitkit.hdl_check(gait, activations=2)       # the Amaranth controller against the model
print(f"HDL: {check.frames} PWM frames x 12 servos equal the model")

# %%
result = gaitkit.physics(gait, activations=300)      # the MuJoCo stand-in for the robot
print(f"physics: {result.distance_cm:.1f} cm, turned {result.heading_deg:+.1f} deg, upright {result.upright}")
