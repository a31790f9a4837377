"""The leg-state model's rules, each written once (docs/model.md defines them; this is that definition).

Plain Python on integers, floats and small arrays: the scalar reference (:mod:`sim.model`) runs these functions
as they are, and the compiled kernel (:mod:`sim.kernel`) compiles the very same functions with numba. So the two
cannot drift apart, and their results are equal bit for bit: every float computed here is rounded to an integer
before it leaves a rule, and the operations run in the same order in both (numba keeps IEEE semantics; no
fast-math).

Two profiles (:data:`PAPER`, :data:`GAITKIT`) select between the paper's Figure 3 and gaitkit's planar model.
"""

import math

import numpy as np

__all__ = [
    "GAITKIT",
    "HEADING_UNITS",
    "HELPERS",
    "NOT_AN_EDGE",
    "NO_EDGE",
    "ON_LINE",
    "PAPER",
    "POSITION_BITS",
    "PROFILES",
    "SUBUNITS",
    "body_motion",
    "contact",
    "credited_movement",
    "displacement",
    "edge_side",
    "landing_point",
    "move",
    "rate_share",
    "rocked_motion",
    "rocking_support",
    "step_motion",
    "straight_fitness",
    "subunits",
    "support_holds",
    "trig",
]

#: Movement is counted in 1/60 of a length unit: 60 is divisible by every grounded-leg count 1..6.
SUBUNITS = 60
#: The profiles, by number (the kernel takes no strings): the paper's Figure 3 as written, and gaitkit's model.
PAPER, GAITKIT = 0, 1
PROFILES = ("paper", "gaitkit")
#: Headings are integers, in 1/2**24 of a revolution (0.02 millidegrees): exact to add, and far finer than
#: the rounding of one step's turn could show over any walk.
HEADING_UNITS = 1 << 24
#: World positions are integers with this many fractional bits below a subunit, and cos and sin are rounded to
#: as many: a body-frame step turned into the world is exact (no rounding), so steps add linearly. A walk of
#: 100,000 activations stays far inside int64 (a step is under 2**14 subunits; 2**14 * 2**20 * 2**17 = 2**51).
POSITION_BITS = 20
_RADIANS_PER_UNIT = 2 * math.pi / HEADING_UNITS
# trig()'s tables: cos and sin of the heading's top 12 bits and of its bottom 12 bits, at 30 fractional bits.
_TABLE_BITS = 12
_TABLE_SIZE = 1 << _TABLE_BITS
_TABLE_ONE_BITS = 30
_COS_COARSE = np.array([round(math.cos(2 * math.pi * i / _TABLE_SIZE) * (1 << _TABLE_ONE_BITS))
                        for i in range(_TABLE_SIZE)], dtype=np.int64)
_SIN_COARSE = np.array([round(math.sin(2 * math.pi * i / _TABLE_SIZE) * (1 << _TABLE_ONE_BITS))
                        for i in range(_TABLE_SIZE)], dtype=np.int64)
_COS_FINE = np.array([round(math.cos(2 * math.pi * i / HEADING_UNITS) * (1 << _TABLE_ONE_BITS))
                      for i in range(_TABLE_SIZE)], dtype=np.int64)
_SIN_FINE = np.array([round(math.sin(2 * math.pi * i / HEADING_UNITS) * (1 << _TABLE_ONE_BITS))
                      for i in range(_TABLE_SIZE)], dtype=np.int64)


def rate_share(rate, profile, half):
    """The part of a per-activation ``rate`` moved in ``half`` of an activation.

    :data:`GAITKIT` looks twice per activation: half 0 moves ``floor(rate / 2)``, half 1 the rest. Clamped moves
    in one direction compose, so both halves end exactly where one whole move would. :data:`PAPER` applies
    Figure 3 once per activation: the whole rate in half 0, and there is no half 1.
    """
    if profile == PAPER:
        return rate if half == 0 else 0
    first = rate // 2
    return first if half == 0 else rate - first


def move(position, bit, on, off, low, high):
    """A coordinate's position after a move by ``on`` when ``bit`` is 1 (clamped at ``high``), else back by
    ``off`` (clamped at ``low``): Figure 3's steps 1 and 3 for one leg."""
    if bit:
        return min(position + on, high)
    return max(position - off, low)


def contact(ups, tolerance):
    """Which feet touch the floor, from the feet's heights ``ups`` (above the belly plane): ``(mask, below)``.

    The rigid body rests on its lowest feet: ``mask`` (bit i = leg i) holds the feet below the belly plane within
    ``tolerance`` of the lowest one. ``below`` holds every foot below the belly plane: where a body that tips
    off its lowest feet can come to rest. Both are 0 when no foot reaches below the belly: it lies on it.
    """
    low = ups[0]
    for i in range(1, 6):
        low = min(low, ups[i])
    mask = below = 0
    if low >= 0:
        return mask, below
    for i in range(6):
        if ups[i] < 0:
            below |= 1 << i
            if ups[i] <= low + tolerance:
                mask |= 1 << i
    return mask, below


def support_holds(feet_x, feet_y, mask, com_x, com_y, margin):
    """True if the feet in ``mask`` (bit i = leg i), at (``feet_x``, ``feet_y``), can hold the body: at least
    three of them, not all on one line, and the centre of mass inside their support polygon, at least
    ``margin`` from every edge.

    Exact in integers: an edge is a line through two grounded feet with every grounded foot on one (closed)
    side of it, and the CoM's distance ``cross / |b - a|`` to it is compared squared.
    """
    count = 0
    for i in range(6):
        count += (mask >> i) & 1
    if count < 3:
        return False
    collinear = True
    for a in range(6):
        for b in range(a + 1, 6):
            side = edge_side(feet_x, feet_y, mask, a, b)
            if side == NO_EDGE or side == ON_LINE:  # noqa: SIM109 (numba builds a tuple for "in")
                continue
            collinear = False
            if side == NOT_AN_EDGE:
                continue
            ax, ay = feet_x[a], feet_y[a]
            dx, dy = feet_x[b] - ax, feet_y[b] - ay
            com = side * (dx * (com_y - ay) - dy * (com_x - ax))
            if com < 0 or com * com < margin * margin * (dx * dx + dy * dy):
                return False
    return not collinear


#: :func:`edge_side`'s answers besides +1 (every grounded foot on the left of a -> b) and -1 (on the right).
NOT_AN_EDGE = 0      #: grounded feet on both sides
ON_LINE = 2          #: every grounded foot on the line through a and b
NO_EDGE = 3          #: a or b not grounded, or both at one point: no line


def edge_side(feet_x, feet_y, mask, a, b):
    """Which side of the line from grounded foot ``a`` to grounded foot ``b`` the feet in ``mask`` are on: +1
    all on its left (closed: on the line counts), -1 all on its right, or :data:`NOT_AN_EDGE`, :data:`ON_LINE`,
    :data:`NO_EDGE`. A support polygon's edges are the lines with a side. Exact in integers.

    A helper of other rules (:data:`HELPERS`): compiled wherever a compiled rule calls it."""
    if not ((mask >> a) & 1 and (mask >> b) & 1):
        return NO_EDGE
    ax, ay = feet_x[a], feet_y[a]
    dx, dy = feet_x[b] - ax, feet_y[b] - ay
    if dx == 0 and dy == 0:
        return NO_EDGE
    left = right = True
    for k in range(6):
        if (mask >> k) & 1:
            side = dx * (feet_y[k] - ay) - dy * (feet_x[k] - ax)
            left &= side >= 0
            right &= side <= 0
    if left and right:
        return ON_LINE
    if left:
        return 1
    return -1 if right else NOT_AN_EDGE


def landing_point(m, feet_x, feet_y, values, belly_front, belly_rear, belly_half_y):
    """``(x, y, value)`` of point ``m`` of :func:`rocking_support`: foot ``m`` (0-5) with its ``values[m]``, or
    belly corner ``m - 6`` (front right, front left, rear right, rear left) with 0 (a height, or a movement: the
    belly neither stands raised nor pushes). A helper of other rules (:data:`HELPERS`)."""
    if m < 6:
        return feet_x[m], feet_y[m], values[m]
    return (belly_front if m < 8 else belly_rear), (-belly_half_y if m % 2 == 0 else belly_half_y), 0


def credited_movement(delta, mask, balanced, penalty, weight):
    """The paper's Figure 3, steps 4 to 6, in subunits: the mean backward movement ``delta`` of the grounded
    feet (``mask``), less ``penalty`` (subunits) when not ``balanced``, less ``weight`` times half the
    difference of the per-side means (legs 0, 2, 4 right; 1, 3, 5 left). Exact: 60 divides by every count."""
    count_right = count_left = thrust_right = thrust_left = 0
    for i in range(6):
        if (mask >> i) & 1:
            if i % 2 == 0:
                count_right += 1
                thrust_right += delta[i]
            else:
                count_left += 1
                thrust_left += delta[i]
    count = count_right + count_left
    movement = (SUBUNITS // count) * (thrust_right + thrust_left) if count else 0
    if not balanced:
        movement -= penalty
    if count_right and count_left:
        # Per-side means in sixtieths are multiples of 10, so half their difference is exact.
        difference = (SUBUNITS // count_right) * thrust_right - (SUBUNITS // count_left) * thrust_left
        movement -= weight * abs(difference) // 2
    return movement


def body_motion(feet_x, feet_y, delta, mask, balanced, com_x, com_y, tipped_percent, loads):
    """gaitkit's planar body motion while the feet in ``mask`` stand at (``feet_x``, ``feet_y``) and move back
    by ``delta`` in the body frame: ``(forward, left, turn)``, forward and left in subunits of the body frame,
    turn in :data:`HEADING_UNITS` counter-clockwise.

    Loads: equal-stiffness legs share the weight linearly in position, ``N_i = a + b x_i + c y_i``, with the
    three constants set by equilibrium (the loads sum to the weight and their centroid is the CoM); a foot whose
    share comes out negative lifts (share 0), and the rest are scaled to sum to one. Fewer than three feet, or
    feet on one line, share equally. Motion: the rigid planar motion ``(t_x, t_y, w)`` that keeps the feet
    planted best, by least squares weighted by load (friction grips a loaded foot harder):
    ``w = -sum N (y - ybar)(d - dbar) / sum N |p - pbar|^2``, ``t_x = dbar + w ybar``, ``t_y = -w xbar``, the bars
    load-weighted means. A body out of balance tips onto its belly edge, which drags: it moves by
    ``tipped_percent`` % of that motion. ``loads`` (six floats) receives the load shares (not normalised).
    """
    n = 0
    for i in range(6):
        n += (mask >> i) & 1
    if n == 0:
        return 0, 0, 0
    # Loads, in coordinates centred on the CoM (better conditioned): solve [[n, Sx, Sy], [Sx, Sxx, Sxy],
    # [Sy, Sxy, Syy]] (a, b, c) = (1, 0, 0) by cofactors.
    sx = sy = sxx = sxy = syy = 0.0
    for i in range(6):
        if (mask >> i) & 1:
            x = float(feet_x[i] - com_x)
            y = float(feet_y[i] - com_y)
            sx += x
            sy += y
            sxx += x * x
            sxy += x * y
            syy += y * y
    c00 = sxx * syy - sxy * sxy
    c01 = sxy * sy - sx * syy
    c02 = sx * sxy - sxx * sy
    det = n * c00 + sx * c01 + sy * c02
    scale = (sxx + syy) * (sxx + syy) * n
    even = n < 3 or det <= 1e-9 * scale
    total = mx = my = md = 0.0
    for i in range(6):
        loads[i] = 0.0
        if (mask >> i) & 1:
            loads[i] = 1.0
            if not even:
                loads[i] = max((c00 + c01 * float(feet_x[i] - com_x) + c02 * float(feet_y[i] - com_y)) / det, 0.0)
            total += loads[i]
            mx += loads[i] * feet_x[i]
            my += loads[i] * feet_y[i]
            md += loads[i] * delta[i]
    if total <= 0.0:
        return 0, 0, 0
    mx /= total
    my /= total
    md /= total
    spread = covariance = 0.0
    for i in range(6):
        x = feet_x[i] - mx
        y = feet_y[i] - my
        spread += loads[i] * (x * x + y * y)
        covariance += loads[i] * y * (delta[i] - md)
    w = -covariance / spread if spread > 0.0 else 0.0
    forward = md + w * my
    left = -w * mx
    if not balanced:
        factor = tipped_percent / 100.0
        forward *= factor
        left *= factor
        w *= factor
    return (math.floor(forward * SUBUNITS + 0.5), math.floor(left * SUBUNITS + 0.5),
            math.floor(w / _RADIANS_PER_UNIT + 0.5))


def rocking_support(feet_x, feet_y, ups, mask, com_x, com_y, belly_front, belly_rear, belly_half_y):
    """Where a body rocks to that stands on the feet in ``mask`` with its centre of mass inside their support
    polygon but nearer than the balance margin to an edge: ``(a, b, m)``, the feet ``a`` and ``b`` of its weakest
    edge (the one nearest the CoM) and the point ``m`` it lands on when it tips over that edge, a foot (0-5) or
    a belly corner (6 + k: front right, front left, rear right, rear left); ``(-1, -1, -1)`` if there is no
    edge or nothing beyond it.

    The body turns about the edge, whose feet stand at their heights ``ups``; of the points beyond it (the other
    feet at their heights, raised ones too, and the belly's corners at height 0: the box of ``belly_front``,
    ``belly_rear`` in x and +-``belly_half_y`` in y) it lands on the one it reaches at the smallest angle:
    the least rise above the edge per unit of distance beyond it. Distances and ratios are floats, computed in
    one order, compared strictly: the first of equals wins.
    """
    best = -1.0
    edge_a = edge_b = -1
    outward = 0
    for a in range(6):
        for b in range(a + 1, 6):
            sign = edge_side(feet_x, feet_y, mask, a, b)
            if sign != 1 and sign != -1:
                continue
            ax, ay = feet_x[a], feet_y[a]
            dx, dy = feet_x[b] - ax, feet_y[b] - ay
            com = dx * (com_y - ay) - dy * (com_x - ax)
            distance = sign * com / math.sqrt(float(dx * dx + dy * dy))
            if edge_a < 0 or distance < best:
                best, edge_a, edge_b, outward = distance, a, b, -sign
    if edge_a < 0:
        return -1, -1, -1
    ax, ay = feet_x[edge_a], feet_y[edge_a]
    dx, dy = feet_x[edge_b] - ax, feet_y[edge_b] - ay
    length = math.sqrt(float(dx * dx + dy * dy))
    height = (ups[edge_a] + ups[edge_b]) / 2.0
    landing = -1
    steepest = 0.0
    for m in range(10):
        if m in (edge_a, edge_b):
            continue
        x, y, z = landing_point(m, feet_x, feet_y, ups, belly_front, belly_rear, belly_half_y)
        beyond = outward * (dx * (y - ay) - dy * (x - ax)) / length
        if beyond <= 0.0:
            continue
        slope = (z - height) / beyond
        if landing < 0 or slope < steepest:
            landing, steepest = m, slope
    if landing < 0:
        return -1, -1, -1
    return edge_a, edge_b, landing


def rocked_motion(x_a, y_a, d_a, x_b, y_b, d_b, x_m, y_m, d_m):
    """gaitkit's planar motion of a body rocked onto three points (:func:`rocking_support`) at (``x``, ``y``)
    moving back by ``d`` in the body frame (a belly corner by 0): :func:`body_motion`'s least-squares rigid
    motion with the three points gripping alike, ``(forward, left, turn)`` rounded as there, and not scaled down:
    a body rocking on a raised foot or a belly corner does not drag its belly edge."""
    mx = (x_a + x_b + x_m) / 3.0
    my = (y_a + y_b + y_m) / 3.0
    md = (d_a + d_b + d_m) / 3.0
    spread = ((x_a - mx) * (x_a - mx) + (y_a - my) * (y_a - my) + (x_b - mx) * (x_b - mx) + (y_b - my) * (y_b - my)
              + (x_m - mx) * (x_m - mx) + (y_m - my) * (y_m - my))
    covariance = (y_a - my) * (d_a - md) + (y_b - my) * (d_b - md) + (y_m - my) * (d_m - md)
    w = -covariance / spread if spread > 0.0 else 0.0
    forward = md + w * my
    left = -w * mx
    return (math.floor(forward * SUBUNITS + 0.5), math.floor(left * SUBUNITS + 0.5),
            math.floor(w / _RADIANS_PER_UNIT + 0.5))


def trig(heading):
    """``(cos, sin)`` of ``heading`` (:data:`HEADING_UNITS`), rounded to :data:`POSITION_BITS` fractional bits.

    Exact integers, the same everywhere: the heading's top and bottom 12 bits index tables of cos and sin at 30
    fractional bits (computed once, here), combined by the angle-sum formulas in integers, then rounded. A few
    table reads instead of two libm calls: the kernel calls this on every turning step.
    """
    h = heading & (HEADING_UNITS - 1)
    coarse, fine = h >> _TABLE_BITS, h & (_TABLE_SIZE - 1)
    cos_a, sin_a = int(_COS_COARSE[coarse]), int(_SIN_COARSE[coarse])
    cos_b, sin_b = int(_COS_FINE[fine]), int(_SIN_FINE[fine])
    shift = 2 * _TABLE_ONE_BITS - POSITION_BITS
    half = 1 << (shift - 1)
    return (cos_a * cos_b - sin_a * sin_b + half) >> shift, (sin_a * cos_b + cos_a * sin_b + half) >> shift


def step_motion(forward_0, left_0, turn_0, forward_1, left_1, turn_1, cos_0, sin_0):
    """One activation's body motion from its two halves' (:func:`body_motion`): ``(forward, left, turn)`` in
    the body frame at the activation's start (subunits; :data:`HEADING_UNITS`). The second half moved in the
    frame the first left behind, turned by ``turn_0``, whose :func:`trig` is ``(cos_0, sin_0)``; rounded to
    subunits."""
    half = 1 << (POSITION_BITS - 1)
    forward = forward_0 + ((forward_1 * cos_0 - left_1 * sin_0 + half) >> POSITION_BITS)
    left = left_0 + ((forward_1 * sin_0 + left_1 * cos_0 + half) >> POSITION_BITS)
    return forward, left, turn_0 + turn_1


def displacement(forward, left, cos, sin):
    """A body-frame displacement (subunits) in world positions (:data:`POSITION_BITS` fractional bits) when the
    body faces the heading whose :func:`trig` is ``(cos, sin)``. Exact, with no rounding: linear, so the
    displacement of many steps taken facing one heading is that of their sum."""
    return forward * cos - left * sin, forward * sin + left * cos


def subunits(position):
    """A world position (:data:`POSITION_BITS` fractional bits) rounded to subunits."""
    return (position + (1 << (POSITION_BITS - 1))) >> POSITION_BITS


def straight_fitness(distance, lateral, heading):
    """The fitness of a walk for a user who wants it straight (``--straight``; ours, not the paper's): the
    ``distance`` along the initial heading less the drift off that line (``|lateral|``, both subunits) and
    less the share ``|heading|`` (radians) of the distance: a walk that turns 0.1 rad forfeits a tenth of its
    distance, besides its drift, and a spin all of it."""
    return distance - abs(lateral) - math.floor(abs(heading) * _RADIANS_PER_UNIT * abs(distance))


#: The rules other rules call. A compiled rule compiles them with it (sim.legs registers them with numba before
#: any rule is compiled); the scalar reference calls them as they are.
HELPERS = (edge_side, landing_point)
