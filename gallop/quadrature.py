"""The transcription's interpolation between nodes and the CoT's quadrature rule.

One Hermite-Simpson interval of length h has nodes at s = 0 (knot), 1/2 (midpoint) and
1 (knot). Between them the transcription's own rule gives

    joint rates   cubic Hermite in (qdot_0, h qddot_0, qdot_1, h qddot_1)
    torques       the quadratic through u_0, u_c, u_1

The CoT integrates |u qdot| with the trapezoidal rule on m + 1 equally spaced points
per interval (m = `power_points`, even): the knots, the midpoint node and m - 2 points
in between. Simpson's rule over the nodes alone was exploited: the optimiser put full
torque exactly where a joint's rate crosses zero at a knot, where Simpson's weight is
small (1/6), and the power between the nodes went unseen (TG2 at 2 m/s, 10/5 grid: CoT
0.258 by Simpson, 0.407 along the interpolated trajectory). Equal weights leave no node
cheaper than another, and the extra points see inside the interval.

Rates from the quadratic through qdot_0, qdot_c, qdot_1 instead, which keeps the slack
constraints bilinear, were exploited more (TG2, 3/2 grid: 21% below the dense CoT,
against 7% with the Hermite rates) and are not offered.

`interpolated_cot` is the independent check: the same trajectory sampled densely.

Public names: hermite_basis, quadratic_basis, sample_fractions, interval_weights,
interpolated_power, cost_of_transport, interpolated_cot, resample_domain.
"""

import numpy as np


def hermite_basis(s):
    """Cubic Hermite basis (h00, h10, h01, h11) at fractions s of the interval."""
    s = np.asarray(s, float)
    return 2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s, -2 * s**3 + 3 * s**2, s**3 - s**2


def quadratic_basis(s):
    """Lagrange basis (l0, lc, l1) through s = 0, 1/2, 1."""
    s = np.asarray(s, float)
    return 2 * (s - 0.5) * (s - 1), -4 * s * (s - 1), 2 * s * (s - 0.5)


def sample_fractions(power_points):
    """Fractions of the interval, other than the nodes, where the CoT samples |u qdot|."""
    m = int(power_points)
    if m < 2 or m % 2:
        raise ValueError(f"power_points must be an even number >= 2, got {power_points}")
    return np.array([j / m for j in range(1, m) if 2 * j != m])


def interval_weights(power_points):
    """Trapezoid weights (units of h) on s = 0, 1/m, ..., 1."""
    m = int(power_points)
    w = np.full(m + 1, 1.0 / m)
    w[[0, -1]] = 0.5 / m
    return w


def interpolated_power(s, h, qdot0, qddot0, qdot1, qddot1, u0, uc, u1):
    """|u qdot| summed over joints at fractions s of one interval: (len(s),)."""
    h00, h10, h01, h11 = hermite_basis(s)
    l0, lc, l1 = quadratic_basis(s)
    rate = (np.outer(h00, qdot0) + np.outer(h10, h * qddot0) + np.outer(h01, qdot1)
            + np.outer(h11, h * qddot1))
    torque = np.outer(l0, u0) + np.outer(lc, uc) + np.outer(l1, u1)
    return np.abs(torque * rate).sum(axis=1)


def resample_domain(t_new, t, q, v, a, others=()):
    """One domain's trajectory at times t_new, by the transcription's interpolants.

    q: cubic Hermite in (q, v) at the knots; v: cubic Hermite in (v, a); a and the
    arrays of `others` (e.g. u, f): the quadratic through knot, midpoint, knot. Node
    arrays are those of one domain (knot, midpoint, knot, ...). Returns (q, v, a,
    [others]) at t_new, which stays consistent with Hermite-Simpson collocation to the
    interpolation error, unlike linear interpolation of the node values.
    """
    n_int = (len(t) - 1) // 2
    t0, T = t[0], t[-1] - t[0]
    h = T / n_int
    pos = np.clip((np.asarray(t_new) - t0) / h, 0.0, n_int)
    i = np.minimum(pos.astype(int), n_int - 1)
    s = (pos - i)[:, None]
    k0, kc, k1 = 2 * i, 2 * i + 1, 2 * i + 2
    h00, h10, h01, h11 = hermite_basis(s)
    l0, lc, l1 = quadratic_basis(s)

    def herm(x, dx):
        return h00 * x[k0] + h10 * h * dx[k0] + h01 * x[k1] + h11 * h * dx[k1]

    def quad(x):
        x = x.reshape(len(x), -1)
        return l0 * x[k0] + lc * x[kc] + l1 * x[k1]

    return herm(q, v), herm(v, a), quad(a), [quad(o) for o in others]


def _intervals(t, domain):
    """(i0, ic, i1, h) of every Hermite-Simpson interval in the stored nodes."""
    for d in np.unique(domain):
        idx = np.flatnonzero(domain == d)
        for k in range(0, len(idx) - 1, 2):
            yield idx[k], idx[k + 1], idx[k + 2], t[idx[k + 2]] - t[idx[k]]


def cost_of_transport(t, qdot, qddot, u, domain, mass, gravity, distance, power_points):
    """CoT by the objective's own rule, from stored nodes (joint rates, accelerations).

    |u qdot| at the three nodes of an interval is taken from the nodes themselves (as the
    NLP's slacks do), between them from the interpolants.
    """
    m = int(power_points)
    between = sample_fractions(m)
    w = interval_weights(m)
    node_w = np.array([w[0], w[m // 2], w[-1]])
    total = 0.0
    for i0, ic, i1, h in _intervals(t, domain):
        at_nodes = np.abs(u[[i0, ic, i1]] * qdot[[i0, ic, i1]]).sum(axis=1)
        p = interpolated_power(between, h, qdot[i0], qddot[i0], qdot[i1], qddot[i1],
                               u[i0], u[ic], u[i1])
        total += h * (float(node_w @ at_nodes) + w[1] * p.sum())
    return total / (mass * gravity * distance)


def interpolated_cot(t, qdot, qddot, u, domain, mass, gravity, distance, samples=64):
    """CoT of the interpolated trajectory, |u qdot| on `samples` points per interval.

    Midpoint rule on a dense sampling: independent of where the objective samples.
    """
    s = (np.arange(samples) + 0.5) / samples
    total = sum(h * interpolated_power(s, h, qdot[i0], qddot[i0], qdot[i1], qddot[i1], u[i0],
                                       u[ic], u[i1]).mean()
                for i0, ic, i1, h in _intervals(t, domain))
    return total / (mass * gravity * distance)
