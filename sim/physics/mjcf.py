"""The MJCF text of a robot's physics stand-in, generated from the same :class:`sim.robot.Robot` as the model.

Plain text, no mujoco import: the generated model can be read, diffed and tested without the simulator.

Each leg is two servos. The **swing** servo turns a link about a vertical hip axis; the hip sits inboard of
the TOML's foot, half a throw behind it, so that the foot is at ``foot`` when completely forward and
``max_back`` behind it when completely back (on an arc of radius ``leg_reach_mm``, shortened where a narrow
robot's hip would come within 10 mm of the centre line). The **lift** servo is a
vertical slider: its position is the model's vertical position itself, the foot's height above the belly
plane. Servos are MuJoCo ``intvelocity`` actuators: the control is a velocity (the leg's rate in the
commanded direction), integrated into a setpoint that is clamped to the joint's range and tracked with the
servo's stiffness, damping and force limit: the servo moves to its commanded end at its rate and holds.
"""

import math
from dataclasses import dataclass

from ..activation import LEFT_LEGS, LEG_COUNT, LEG_LABELS
from ..robot import ACTIVATION_MS

__all__ = ["LENGTH_UNIT_M", "LegGeometry", "belly_box", "leg_geometry", "mjcf", "servo_rates"]

#: The robot file's length unit, 0.1 mm, in metres.
LENGTH_UNIT_M = 1e-4
#: A hip stays at least this far (or half the foot's distance) off the body's centre line.
_HIP_MARGIN_M = 0.01
_ACTIVATION_S = ACTIVATION_MS / 1000


@dataclass(frozen=True)
class LegGeometry:
    """Where one leg's joints sit, in metres and radians, body frame (origin on the belly plane)."""

    hip_x: float
    hip_y: float
    side: int            #: +1 left, -1 right
    reach: float         #: hip axis to foot
    swing_range: float   #: the swing joint turns from 0 (completely forward) to this (completely back)
    foot_dx: float       #: foot offset from the hip at swing 0
    foot_dy: float

    def swing_angle(self, back):
        """The swing angle that puts the foot ``back`` (metres) behind completely forward."""
        half = self.swing_range / 2
        return half - math.asin(max(-1.0, min(1.0, (self.reach * math.sin(half) - back) / self.reach)))


def leg_geometry(robot):
    """The six legs' :class:`LegGeometry`."""
    legs = []
    for index, leg in enumerate(robot.legs):
        side = 1 if index in LEFT_LEGS else -1
        half_throw = leg.max_back * LENGTH_UNIT_M / 2
        inboard = abs(leg.foot_y) * LENGTH_UNIT_M
        inboard -= min(_HIP_MARGIN_M, inboard / 2)
        reach = min(robot.physics.leg_reach_mm * 1e-3, math.hypot(half_throw, inboard))
        half_angle = math.asin(half_throw / reach)
        dx, dy = half_throw, side * reach * math.cos(half_angle)
        legs.append(LegGeometry(hip_x=leg.foot_x * LENGTH_UNIT_M - dx, hip_y=leg.foot_y * LENGTH_UNIT_M - dy,
                                side=side, reach=reach, swing_range=2 * half_angle, foot_dx=dx, foot_dy=dy))
    return tuple(legs)


def belly_box(robot):
    """The belly box's ``(centre_x, half_x, half_y)`` in metres, body frame: it spans the hips in x (and two
    foot radii beyond them) and reaches the nearest hip in y; its underside is the belly plane. The leg-state
    model's rocking rule lands on its corners (sim.rules.rocking_support)."""
    geometry = leg_geometry(robot)
    xs = [g.hip_x for g in geometry]
    half_x = (max(xs) - min(xs)) / 2 + robot.physics.foot_radius_mm * 1e-3 * 2
    centre_x = (max(xs) + min(xs)) / 2
    half_y = min(abs(g.hip_y) for g in geometry)
    return centre_x, half_x, half_y


def servo_rates(robot):
    """Per leg ``(up, down, back, forward)`` servo speeds: m/s for lift, rad/s for swing.

    The model's rate per 100 ms activation; the swing servo covers its angle in the same number of
    activations as the model covers ``max_back``.
    """
    rates = []
    for leg, geometry in zip(robot.legs, leg_geometry(robot), strict=True):
        per_unit = geometry.swing_range / leg.max_back
        rates.append((leg.rate_up * LENGTH_UNIT_M / _ACTIVATION_S, leg.rate_down * LENGTH_UNIT_M / _ACTIVATION_S,
                      leg.rate_back * per_unit / _ACTIVATION_S, leg.rate_forward * per_unit / _ACTIVATION_S))
    return tuple(rates)


def _f(*values):
    return " ".join(f"{v:.9g}" for v in values)


def mjcf(robot):
    """The MJCF document (a string) of ``robot``'s physics stand-in."""
    p = robot.physics
    geometry = leg_geometry(robot)
    rates = servo_rates(robot)
    leg_mass = p.leg_mass_g * 1e-3
    radius = p.foot_radius_mm * 1e-3
    height = p.body_height_mm * 1e-3
    # The body box spans the hips, which sit on its sides.
    centre_x, half_x, half_y = belly_box(robot)
    mass = p.body_mass_g * 1e-3
    inertia = [mass / 3 * (b * b + c * c) for b, c in ((half_y, height / 2), (half_x, height / 2), (half_x, half_y))]
    com = (robot.com_x * LENGTH_UNIT_M, robot.com_y * LENGTH_UNIT_M, height / 2)
    stand = -min(leg.start_up for leg in robot.legs) * LENGTH_UNIT_M

    lines = [
        f'<mujoco model="{_escape(robot.name)}">',
        '  <compiler angle="radian" autolimits="true"/>',
        f'  <option timestep="{_f(p.timestep_ms * 1e-3)}" integrator="implicitfast"/>',
        '  <default>',
        f'    <geom contype="2" conaffinity="1" friction="{_f(p.friction)} 0.005 0.0001"/>',
        '  </default>',
        '  <worldbody>',
        f'    <geom name="floor" type="plane" size="0 0 1" contype="1" conaffinity="1" friction="{_f(p.friction)}'
        ' 0.005 0.0001"/>',
        f'    <body name="body" pos="0 0 {_f(stand + 2 * radius)}">',
        '      <freejoint name="root"/>',
        f'      <inertial pos="{_f(*com)}" mass="{_f(mass)}" diaginertia="{_f(*inertia)}"/>',
        f'      <geom name="belly" type="box" pos="{_f(centre_x, 0, height / 2)}"'
        f' size="{_f(half_x, half_y, height / 2)}" mass="0"/>',
    ]
    for index, g in enumerate(geometry):
        label = LEG_LABELS[index]
        leg = robot.legs[index]
        lift_emf, swing_emf = _back_emf(p, rates[index])
        link_inertia = leg_mass / 2 * g.reach ** 2 / 12
        lines += [
            f'      <body name="{label}_swing" pos="{_f(g.hip_x, g.hip_y, 0)}">',
            f'        <joint name="{label}_swing" type="hinge" axis="0 0 {g.side}" range="0 {_f(g.swing_range)}"'
            f' armature="{_f(p.swing_armature)}" damping="{_f(swing_emf)}"/>',
            f'        <inertial pos="{_f(g.foot_dx / 2, g.foot_dy / 2, 0)}" mass="{_f(leg_mass / 2)}"'
            f' diaginertia="{_f(link_inertia, link_inertia, link_inertia)}"/>',
            f'        <geom type="capsule" fromto="0 0 0 {_f(g.foot_dx, g.foot_dy, 0)}" size="{_f(radius / 2)}"'
            ' contype="0" conaffinity="0" mass="0"/>',
            f'        <body name="{label}_lift" pos="{_f(g.foot_dx, g.foot_dy, 0)}">',
            f'          <joint name="{label}_lift" type="slide" axis="0 0 1"'
            f' range="{_f(leg.max_down * LENGTH_UNIT_M, leg.max_up * LENGTH_UNIT_M)}"'
            f' armature="{_f(p.lift_armature)}" damping="{_f(lift_emf)}"/>',
            f'          <geom name="{label}_foot" type="sphere" pos="0 0 {_f(radius)}" size="{_f(radius)}"'
            f' mass="{_f(leg_mass / 2)}"/>',
            '        </body>',
            '      </body>',
        ]
    lines += ['    </body>', '  </worldbody>', '  <actuator>']
    # Actuator order: for each leg, lift then swing, as the activation's bits (vertical, horizontal).
    for index, g in enumerate(geometry):
        label = LEG_LABELS[index]
        leg = robot.legs[index]
        up, down, back, forward = rates[index]
        lines += [
            f'    <intvelocity name="{label}_lift" joint="{label}_lift" kp="{_f(p.lift_stiffness)}"'
            f' kv="{_f(p.lift_damping)}" ctrlrange="{_f(-down, up)}"'
            f' actrange="{_f(leg.max_down * LENGTH_UNIT_M, leg.max_up * LENGTH_UNIT_M)}"'
            f' forcerange="{_f(-p.lift_force, p.lift_force)}"/>',
            f'    <intvelocity name="{label}_swing" joint="{label}_swing" kp="{_f(p.swing_stiffness)}"'
            f' kv="{_f(p.swing_damping)}" ctrlrange="{_f(-forward, back)}" actrange="0 {_f(g.swing_range)}"'
            f' forcerange="{_f(-p.swing_torque, p.swing_torque)}"/>',
        ]
    lines += ['  </actuator>', '</mujoco>', '']
    assert len(geometry) == LEG_COUNT
    return "\n".join(lines)


def _back_emf(p, rates):
    """Joint damping outside the servo's force limit: the limit falls to zero at the motor's no-load speed."""
    if p.motor_speed_factor == 0:
        return 0.0, 0.0
    up, down, back, forward = rates
    return (p.lift_force / (p.motor_speed_factor * max(up, down)),
            p.swing_torque / (p.motor_speed_factor * max(back, forward)))


def _escape(text):
    return text.replace("&", "&amp;").replace('"', "&quot;").replace("<", "&lt;").replace(">", "&gt;")
