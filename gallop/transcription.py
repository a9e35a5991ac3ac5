"""Direct collocation of one gallop's periodic stride as an NLP.

Transcription: Hermite-Simpson in separated form on (q, v) and (v, a) per interval,
with knots and midpoints all stored nodes. At every node the full inverse dynamics
holds, M(q) a + h(q, v) = S^T u + sum_stance J_i^T f_i.

Contact without redundancy: a stance foot's position is fixed once, at its touchdown
knot (height = foot radius); its velocity is zero at every node, the first node of a
domain through the event (impact map J_c v+ = 0 at a touchdown, continuity at a
liftoff) and the others by J v = 0; and its acceleration J a + dJ v = 0 at the first
node of each domain. For a linear constraint this set is exactly determined: pinning
positions at every node as well repeats the velocity conditions (the Jacobian turns
nearly singular and Ipopt stalls), while acceleration-level pinning alone lets the
optimiser accumulate foot velocity between nodes (measured: 0.4 m/s, 2 cm of slip on
a coarse grid, and a CoT half the true one). What remains is the position drift of
the velocity-level form, which `verify` measures at every stored node.

Footfall order: the domain sequence fixes which foot of each pair lands first; each
pair's touchdown lag is also held under half a stride (`bounds.lag_margin`), the
condition for the lags to classify as the gait claimed (gallop.gaits.touchdown_lags).

The CoT objective integrates |u_j qdot_j| with the trapezoidal rule on the nodes and on
points between them (gallop.quadrature: the transcription's interpolation of rates and
torques), so the stored nodes alone reproduce the optimiser's value. |p| is either
the exact slack form s >= +-u_j qdot_j (s = |u_j qdot_j| at the optimum;
`objective.power_abs: slack`) or SPEC 3's smooth sqrt(p^2 + eps) (`smooth`, no slack
variables); the CoT reported (`objectives["cot_exact"]`) is plain |p| in both.

Public names: Layout, Transcription, build_nlp.
"""

from dataclasses import dataclass, field

import casadi as ca
import numpy as np

from gallop.compiled import NODE_OUT
from gallop.contact import friction_pyramid, pyramid_coefficient, pyramid_edges
from gallop.gaits import touchdown_lags
from gallop.quadrature import hermite_basis, interval_weights, quadratic_basis, sample_fractions
from gallop.robot import FEET

A_SCALE = 10.0  # accelerations are decision variables in units of 10 m/s^2
S_SCALE = 10.0  # power slacks in units of 10 W


class Layout:
    """Named blocks of the decision vector: name -> (offset, shape)."""

    def __init__(self):
        self.blocks, self.size = {}, 0

    def add(self, name, rows, cols=1):
        self.blocks[name] = (self.size, (rows, cols))
        self.size += rows * cols

    def index(self, name):
        """Integer index array (rows, cols), column-major like casadi's reshape."""
        off, (r, c) = self.blocks[name]
        return off + np.arange(r * c).reshape(c, r).T

    def view(self, x, name):
        off, (r, c) = self.blocks[name]
        return ca.reshape(x[off:off + r * c], r, c)


@dataclass
class Constraints:
    """Accumulates g(x) with its bounds and a name per row range."""

    g: list = field(default_factory=list)
    lb: list = field(default_factory=list)
    ub: list = field(default_factory=list)
    names: list = field(default_factory=list)
    size: int = 0

    def add(self, name, expr, lb, ub):
        expr = ca.vec(expr)
        n = expr.shape[0]
        self.g.append(expr)
        self.lb.append(np.broadcast_to(np.asarray(lb, float), (n,)).ravel())
        self.ub.append(np.broadcast_to(np.asarray(ub, float), (n,)).ravel())
        self.names.append((name, self.size, self.size + n))
        self.size += n


def _foot_rows(feet):
    return [3 * FEET.index(f) + k for f in sorted(feet, key=FEET.index) for k in range(3)]


class Transcription:
    """The NLP of one gait on one grid. Build with `build_nlp`.

    Attributes
    ----------
    nlp : dict
        {'x', 'f', 'g'} for casadi.nlpsol; `objectives` holds the alternatives.
    lbx, ubx, lbg, ubg : arrays
    layout : Layout
    intervals : list of int, Hermite-Simpson intervals per domain
    """

    def __init__(self, robot, funcs, gait, speed, config):
        self.robot, self.funcs, self.gait, self.speed = robot, funcs, gait, speed
        self.config = config
        grid = config["grid"]
        self.intervals = [grid["intervals_single"] if gait.domain_kind(d) == "single"
                          else grid["intervals_other"] for d in range(gait.n_domains)]
        self.weight = robot.mass * robot.gravity  # force scale, N
        self.power_points = config["objective"]["power_points"]
        self.slack_abs = config["objective"]["power_abs"] == "slack"
        self.smoothing = config["objective"]["power_smoothing"]  # W^2
        self.fractions = sample_fractions(self.power_points)  # |u qdot| samples between nodes
        self._allocate()
        self._bounds()
        self.x = ca.MX.sym("x", self.layout.size)
        self.con = Constraints()
        self._slack_power = []  # (slack indices, power expression) pairs
        self._power = []  # per domain: u qdot at the nodes (12, n) and between them
        # the constraints are built on symbols for the node outputs, substituted below:
        # gallop.derivatives exploits that split (g = G(x, N(x)), linear in N)
        self.node_out = [ca.MX.sym(f"node{d}", 54, n) for d, n in enumerate(self.node_counts())]
        self._node_constraints()
        self._collocation()
        self._events()
        self._stride()
        self._footfall_lags()
        self.objectives = self._objectives()
        self.lbg, self.ubg = np.concatenate(self.con.lb), np.concatenate(self.con.ub)
        self.g_split = ca.vertcat(*self.con.g)
        node_values = [self.funcs.node.map(n)(self.node_inputs(d))
                       for d, n in enumerate(self.node_counts())]
        self.g = ca.substitute([self.g_split], self.node_out, node_values)[0]
        self._structure, self._derivatives = None, {}  # built on first use

    # -- decision vector ------------------------------------------------------------
    def _allocate(self):
        lay = self.layout = Layout()
        for d, k in enumerate(self.intervals):
            n = 2 * k + 1
            lay.add(f"T{d}", 1)
            slacks = 12 if self.slack_abs else 0  # power slacks (none for the smooth |p|)
            for name, rows in (("q", 18), ("v", 18), ("a", 18), ("u", 12), ("f", 12), ("s", slacks)):
                lay.add(f"{name}{d}", rows, n)
            lay.add(f"w{d}", slacks, len(self.fractions) * k)  # power slacks between the nodes
        for e, event in enumerate(self.gait.events):
            if event.kind == "touchdown":  # 4 pyramid-edge weights per foot in stance after
                lay.add(f"impulse{e}", 4 * (1 + len(self._old_feet(e))))

    def _bounds(self):
        lay, r, b = self.layout, self.robot, self.config["bounds"]
        lbx, ubx = np.full(lay.size, -np.inf), np.full(lay.size, np.inf)
        acc = b["acceleration"] / A_SCALE
        for d, k in enumerate(self.intervals):
            n = 2 * k + 1
            idx = {name: lay.index(f"{name}{d}") for name in "qvaufs"}
            lbx[lay.index(f"T{d}")], ubx[lay.index(f"T{d}")] = b["domain_duration"]
            lbx[idx["q"]], ubx[idx["q"]] = r.q_lower[:, None], r.q_upper[:, None]
            lbx[idx["v"]], ubx[idx["v"]] = -r.v_limit[:, None], r.v_limit[:, None]
            lbx[idx["a"]], ubx[idx["a"]] = -acc, acc
            lbx[idx["u"]], ubx[idx["u"]] = -r.tau_limit[:, None], r.tau_limit[:, None]
            # power slacks: no bound s >= 0, which s >= +-u qdot implies and which makes
            # three constraints active where u qdot = 0, a degenerate vertex (measured with
            # no slack bounds: 188 against 244 iterations, TG2 warm to 2.1 m/s); the
            # peak-power bound stays, a harmless cap on slacks the objective holds down
            peak = (r.tau_limit * r.v_limit[6:])[:, None] / S_SCALE
            if self.slack_abs:
                ubx[idx["s"]] = peak
                ubx[lay.index(f"w{d}")] = peak
            stance = _foot_rows(self.gait.stances[d])
            swing = [i for i in range(12) if i not in stance]
            lbx[idx["f"][swing]], ubx[idx["f"][swing]] = 0.0, 0.0
            lbx[idx["f"][stance[2::3]]] = 0.0  # f_z >= 0
            event = self.gait.events[d]
            if event.kind == "liftoff":  # the lifting foot's force reaches 0 at the event
                rows = _foot_rows([event.foot])
                lbx[idx["f"][rows, n - 1]], ubx[idx["f"][rows, n - 1]] = 0.0, 0.0
        first = lay.index("q0")[:, 0]
        lbx[first[[0, 3]]], ubx[first[[0, 3]]] = 0.0, 0.0  # x = 0 and yaw = 0 at stride start
        for e, event in enumerate(self.gait.events):
            if event.kind == "touchdown":
                lbx[lay.index(f"impulse{e}")] = 0.0  # inside the friction pyramid
        self.lbx, self.ubx = lbx, ubx

    def domain(self, d, x=None):
        """Symbolic (or numeric, from `x`) blocks of domain d in physical units."""
        x = self.x if x is None else x
        lay = self.layout
        return dict(T=lay.view(x, f"T{d}"), q=lay.view(x, f"q{d}"), v=lay.view(x, f"v{d}"),
                    a=A_SCALE * lay.view(x, f"a{d}"), u=lay.view(x, f"u{d}"),
                    f=self.weight * lay.view(x, f"f{d}"), s=S_SCALE * lay.view(x, f"s{d}"),
                    w=S_SCALE * lay.view(x, f"w{d}"))

    def _mu(self):
        return pyramid_coefficient(self.config["bounds"]["friction"])

    def _old_feet(self, e):
        """Feet in stance both before and after touchdown event e."""
        nd = self.gait.n_domains
        return sorted(self.gait.stances[e] & self.gait.stances[(e + 1) % nd], key=FEET.index)

    def impulse(self, e, x=None):
        """(12,) impulse (N s, world) of touchdown e, zero for feet not in stance after it.

        Each foot's impulse is a non-negative combination of the friction pyramid's
        edges: unilateral and within friction with bounds only, so there are no
        degenerate apex rows where an impulse vanishes (as the old stance feet's do).
        """
        x = self.x if x is None else x
        w = self.layout.view(x, f"impulse{e}")
        feet = [self.gait.events[e].foot] + self._old_feet(e)
        edges = ca.DM(pyramid_edges(self._mu()))
        blocks = [ca.mtimes(edges, w[4 * feet.index(f):4 * feet.index(f) + 4]) if f in feet
                  else ca.DM.zeros(3) for f in FEET]
        return self.robot.mass * ca.vertcat(*blocks)

    def impulse_weights(self, e, impulse):
        """Edge weights reproducing a (4, 3) impulse (inverse of `impulse`), clipped at 0."""
        mu = self._mu()
        lam = np.asarray(impulse) / self.robot.mass
        out = []
        for f in [self.gait.events[e].foot] + self._old_feet(e):
            lx, ly, lz = lam[FEET.index(f)]
            beta = lz / 4 + lx / (4 * mu) * np.array([1, 1, -1, -1]) + ly / (4 * mu) * np.array([1, -1, 1, -1])
            out.append(np.maximum(beta, 0.0))
        return np.concatenate(out)

    # -- constraints ----------------------------------------------------------------
    def node_inputs(self, d, x=None):
        """Inputs (78, n) of the node function at the nodes of domain d (linear in x)."""
        D = self.domain(d, x)
        return ca.vertcat(D["q"], D["v"], D["a"], D["u"], D["f"])

    def _node_constraints(self):
        con = self.con
        mu = self._mu()
        for d, k in enumerate(self.intervals):
            n = 2 * k + 1
            D = self.domain(d)
            out = self.node_out[d]
            con.add(f"dynamics{d}", out[NODE_OUT["residual"], :], 0.0, 0.0)
            stance = self.gait.stances[d]
            if stance:
                rows = _foot_rows(stance)
                # velocity-level pinning at every node but the first, whose foot velocity
                # the impact map or the velocity continuity of the event already fixes;
                # one acceleration condition per domain removes the discrete mode
                # (constant J a at knots, -J a / 2 at midpoints) that velocity pinning
                # leaves in Hermite-Simpson
                vel = out[NODE_OUT["foot_vel"], :]
                con.add(f"stance_velocity{d}", vel[rows, 1:], 0.0, 0.0)
                acc = out[NODE_OUT["foot_acc"], :]
                con.add(f"stance_acceleration{d}", acc[rows, 0], 0.0, 0.0)
                # the liftoff node's force is fixed at 0: no pyramid there (constant rows)
                lifting = self.gait.events[d].foot if self.gait.events[d].kind == "liftoff" else None
                for foot in sorted(stance, key=FEET.index):
                    i = 3 * FEET.index(foot)
                    cols = n - 1 if foot == lifting else n
                    f = D["f"]
                    fx, fy, fz = f[i, :cols], f[i + 1, :cols], f[i + 2, :cols]
                    pyramid = ca.vertcat(*friction_pyramid(fx, fy, fz, mu))
                    con.add(f"friction{d}_{foot}", pyramid / self.weight, -np.inf, 0.0)
            power = D["u"] * D["v"][6:, :]
            between = self._power_between(d) if len(self.fractions) else ca.MX(12, 0)
            self._power.append((power, between))
            if self.slack_abs:
                con.add(f"power_slack{d}", ca.vertcat(D["s"] - power, D["s"] + power), 0.0, np.inf)
                self._slack_power.append((self.layout.index(f"s{d}"), power))
                if len(self.fractions):
                    con.add(f"power_slack_between{d}",
                            ca.vertcat(D["w"] - between, D["w"] + between), 0.0, np.inf)
                    self._slack_power.append((self.layout.index(f"w{d}"), between))
            self._swing_clearance(d, n, self.robot.foot_radius)

    def _power_between(self, d):
        """u_j qdot_j at the sample fractions of every interval: (12, samples * k).

        Column i * samples + j is sample j of interval i (the layout of w{d}).
        """
        D, k = self.domain(d), self.intervals[d]
        h = D["T"] / k
        rate, acc, u = D["v"][6:, :], D["a"][6:, :], D["u"]
        cols = []
        for i in range(k):
            r0, r1, a0, a1 = rate[:, 2 * i], rate[:, 2 * i + 2], acc[:, 2 * i], acc[:, 2 * i + 2]
            for s in self.fractions:
                h00, h10, h01, h11 = hermite_basis(s)
                l0, lc, l1 = quadratic_basis(s)
                torque = l0 * u[:, 2 * i] + lc * u[:, 2 * i + 1] + l1 * u[:, 2 * i + 2]
                cols.append(torque * (h00 * r0 + h10 * h * a0 + h01 * r1 + h11 * h * a1))
        return ca.horzcat(*cols)

    def _work(self, d, rule="objective"):
        """Trapezoidal integral (J) of |u qdot| over domain d (gallop.quadrature).

        rule: "objective" (the power slacks, or the smooth |p|) or "exact" (fabs).
        """
        D, k = self.domain(d), self.intervals[d]
        w = interval_weights(self.power_points)  # on s = 0, 1/m, ..., 1
        power, between = self._power[d]
        if rule == "exact":
            at_nodes, at_between = ca.fabs(power), ca.fabs(between)
        elif self.slack_abs:
            at_nodes, at_between = D["s"], D["w"]
        else:
            at_nodes, at_between = (ca.sqrt(power ** 2 + self.smoothing),
                                    ca.sqrt(between ** 2 + self.smoothing))
        s_total, w_total = ca.sum1(at_nodes), ca.sum1(at_between)
        knots, mids = s_total[0::2], s_total[1::2]
        work = (w[0] * (2 * ca.sum1(ca.vec(knots)) - knots[0] - knots[-1])
                + w[len(w) // 2] * ca.sum1(ca.vec(mids)) + w[1] * ca.sum1(ca.vec(w_total)))
        return D["T"] / k * work

    def _swing_clearance(self, d, n, radius):
        gait, b = self.gait, self.config["bounds"]
        stance = gait.stances[d]
        swing = [f for f in FEET if f not in stance]
        if not swing:
            return
        z = self.node_out[d][NODE_OUT["foot_pos"], :][2::3, :]
        prev_event = gait.events[d - 1]
        end_event = gait.events[d]
        for foot in swing:
            i = FEET.index(foot)
            nodes = list(range(n))
            if prev_event.kind == "liftoff" and prev_event.foot == foot:
                nodes.remove(0)  # still at the ground where it lifted off
            if end_event.kind == "touchdown" and end_event.foot == foot:
                nodes.remove(n - 1)  # touchdown sets it equal to the radius
            self.con.add(f"swing_height{d}_{foot}", z[i, nodes], radius, np.inf)
            up = b["clearance_flight"] if not stance else b["clearance_stance"]
            self.con.add(f"swing_clearance{d}_{foot}", z[i, (n - 1) // 2], radius + up, np.inf)

    def _collocation(self):
        for d, k in enumerate(self.intervals):
            D = self.domain(d)
            h = D["T"] / k
            q, v, a = D["q"], D["v"], D["a"]
            q0, qc, q1 = q[:, 0:-1:2], q[:, 1::2], q[:, 2::2]
            v0, vc, v1 = v[:, 0:-1:2], v[:, 1::2], v[:, 2::2]
            a0, ac, a1 = a[:, 0:-1:2], a[:, 1::2], a[:, 2::2]
            self.con.add(f"hermite_q{d}", qc - (q0 + q1) / 2 - h / 8 * (v0 - v1), 0.0, 0.0)
            self.con.add(f"hermite_v{d}", vc - (v0 + v1) / 2 - h / 8 * (a0 - a1), 0.0, 0.0)
            self.con.add(f"simpson_q{d}", q1 - q0 - h / 6 * (v0 + 4 * vc + v1), 0.0, 0.0)
            self.con.add(f"simpson_v{d}", v1 - v0 - h / 6 * (a0 + 4 * ac + a1), 0.0, 0.0)

    def _events(self):
        gait, b = self.gait, self.config["bounds"]
        nd = gait.n_domains
        for e, event in enumerate(gait.events):
            before, after = self.domain(e), self.domain((e + 1) % nd)
            q_minus, v_minus = before["q"][:, -1], before["v"][:, -1]
            q_plus, v_plus = after["q"][:, 0], after["v"][:, 0]
            closing = e == nd - 1
            first = 1 if closing else 0  # the stride repeats in all coordinates but x
            self.con.add(f"continuity{e}", q_plus[first:] - q_minus[first:], 0.0, 0.0)
            if event.kind == "liftoff":
                self.con.add(f"velocity_continuity{e}", v_plus - v_minus, 0.0, 0.0)
                continue
            i = FEET.index(event.foot)
            last = self.node_out[e][:, -1]
            p = ca.reshape(last[NODE_OUT["foot_pos"]], 3, 4)
            self.con.add(f"touchdown_height{e}", p[2, i], self.robot.foot_radius,
                         self.robot.foot_radius)
            vel = ca.reshape(last[NODE_OUT["foot_vel"]], 3, 4)[:, i]
            lo = [b["touchdown_velocity_xy"][0]] * 2 + [b["touchdown_velocity_z"][0]]
            hi = [b["touchdown_velocity_xy"][1]] * 2 + [b["touchdown_velocity_z"][1]]
            self.con.add(f"touchdown_velocity{e}", vel, lo, hi)
            lam = self.impulse(e)
            out = self.funcs.impact(ca.vertcat(q_minus, v_minus, v_plus, lam))
            self.con.add(f"impact_map{e}", out[:18] / self.robot.mass, 0.0, 0.0)
            rows = _foot_rows(gait.stances[(e + 1) % nd])
            self.con.add(f"impact_velocity{e}", out[18:][rows], 0.0, 0.0)

    def _stride(self):
        tol = self.config["bounds"]["speed_tolerance"]
        x_end = self.domain(self.gait.n_domains - 1)["q"][0, -1]
        period = self.period()
        self.con.add("average_speed", ca.vertcat(x_end - (self.speed - tol) * period,
                                                 x_end - (self.speed + tol) * period),
                     [0.0, -np.inf], [np.inf, 0.0])

    def _footfall_lags(self):
        """Each pair's touchdown lag under half a stride (gallop.gaits.touchdown_lags):
        the domain order alone fixes which foot of a pair lands first, not that the
        other lands less than half a stride later, which the gait's class needs.

        Measured without it: RGG at 0.5 to 0.8 m/s stretched its fore lag past half a
        stride (stride 0.95 s, 0.42 s gathered flight at 0.6 m/s), a timing that
        classifies as TGE-FL. Linear in the domain durations.
        """
        margin = self.config["bounds"]["lag_margin"]
        durations = [self.domain(d)["T"] for d in range(self.gait.n_domains)]
        fore, hind, period = touchdown_lags(self.gait, durations)
        self.con.add("footfall_lags", ca.vertcat(fore, hind) - (0.5 - margin) * period,
                     -np.inf, 0.0)

    # -- objectives -----------------------------------------------------------------
    def period(self, x=None):
        return sum(self.domain(d, x)["T"] for d in range(self.gait.n_domains))

    def _simpson(self, d, values):
        """Simpson's rule over the nodes of domain d for a (n,) row of values."""
        k = self.intervals[d]
        h = self.domain(d)["T"] / k
        w = np.ones(2 * k + 1)
        w[1::2] = 4.0
        w[2:-1:2] = 2.0
        return h / 6 * ca.mtimes(values, ca.DM(w))

    def _objectives(self):
        x_end = self.domain(self.gait.n_domains - 1)["q"][0, -1]
        mg = self.weight
        work = sum(self._work(d) for d in range(self.gait.n_domains))
        torque_sq = sum(self._simpson(d, ca.sum1(self.domain(d)["u"] ** 2))
                        for d in range(self.gait.n_domains))
        tau = ca.DM(self.robot.tau_limit)
        torque_norm = sum(self._simpson(d, ca.sum1((self.domain(d)["u"] / tau) ** 2))
                          for d in range(self.gait.n_domains))
        cot = work / (mg * x_end)
        exact = sum(self._work(d, "exact") for d in range(self.gait.n_domains)) / (mg * x_end)
        w = self.config["objective"]["torque_regularisation"]
        return {
            "cot_exact": exact,  # the reported CoT: |u qdot| itself at the same points
            "cot": cot + w * torque_sq / (mg * x_end),
            # solved on a slack-free transcription (solve._cold_stages)
            "torque": torque_norm / self.period(),
            "cot_only": cot,
        }

    def nlp(self, stage="cot"):
        return {"x": self.x, "f": self.objectives[stage], "g": self.g}

    def derivatives(self, stage="cot"):
        """nlpsol options jac_g and hess_lag for `stage` (gallop.derivatives), built once."""
        from gallop.derivatives import derivative_functions, node_structure

        if self._structure is None:
            self._structure = node_structure(self)
        if stage not in self._derivatives:
            self._derivatives[stage] = derivative_functions(self, self._structure, self.objectives[stage])
        return self._derivatives[stage]

    # -- packing --------------------------------------------------------------------
    def node_times(self, x):
        """Node times (s) of every domain, concatenated; boundary nodes appear twice."""
        t, start = [], 0.0
        for d, k in enumerate(self.intervals):
            T = float(self.domain(d, ca.DM(x))["T"])
            t.append(start + np.linspace(0.0, T, 2 * k + 1))
            start += T
        return np.concatenate(t)

    def unpack(self, x):
        """Trajectory dict (the arrays of a solution file) from a numeric decision vector."""
        x = ca.DM(x)
        out = {k: [] for k in "qvauf"}
        contact, domain = [], []
        for d in range(self.gait.n_domains):
            D = {k: np.array(v) for k, v in self.domain(d, x).items()}
            for k in "qvau":
                out[k].append(D[k].T)
            n = D["q"].shape[1]
            out["f"].append(D["f"].T.reshape(n, 4, 3))
            contact.append(np.tile([f in self.gait.stances[d] for f in FEET], (n, 1)))
            domain.append(np.full(n, d))
        traj = {k: np.concatenate(v) for k, v in out.items()}
        traj["t"] = self.node_times(x)
        traj["contact"] = np.concatenate(contact)
        traj["domain"] = np.concatenate(domain)
        traj["durations"] = np.array([float(self.domain(d, x)["T"]) for d in range(self.gait.n_domains)])
        imp = np.zeros((self.gait.n_domains, 4, 3))
        for e, event in enumerate(self.gait.events):
            if event.kind == "touchdown":
                imp[e] = np.array(self.impulse(e, x)).reshape(4, 3)
        traj["impulse"] = imp
        return traj

    def pack(self, traj):
        """Decision vector from a trajectory dict with this grid's node layout."""
        x = np.zeros(self.layout.size)
        lay = self.layout
        start = 0
        for d, k in enumerate(self.intervals):
            n = 2 * k + 1
            sl = slice(start, start + n)
            x[lay.index(f"T{d}")] = traj["durations"][d]
            x[lay.index(f"q{d}")] = traj["q"][sl].T
            x[lay.index(f"v{d}")] = traj["v"][sl].T
            x[lay.index(f"a{d}")] = traj["a"][sl].T / A_SCALE
            x[lay.index(f"u{d}")] = traj["u"][sl].T
            x[lay.index(f"f{d}")] = traj["f"][sl].reshape(n, 12).T / self.weight
            start += n
        for e, event in enumerate(self.gait.events):
            if event.kind == "touchdown":
                x[lay.index(f"impulse{e}")[:, 0]] = self.impulse_weights(e, traj["impulse"][e])
        return self.reset_power_slacks(x)

    def reset_power_slacks(self, x):
        """Copy of `x` with every power slack set to the |u qdot| it bounds."""
        x = np.array(x, float)
        if not self._slack_power:
            return x
        if not hasattr(self, "_power_values"):
            self._power_values = ca.Function("power", [self.x], [p for _, p in self._slack_power])
        for (index, _), value in zip(self._slack_power, self._power_values(x)):
            x[index] = np.abs(np.array(value)) / S_SCALE
        return x

    def node_counts(self):
        return [2 * k + 1 for k in self.intervals]


def build_nlp(robot, funcs, gait, speed, config):
    """Transcribe `gait` at `speed` (m/s) with the grid and bounds of `config`.

    `funcs` are the node functions of gallop.compiled.node_functions.
    """
    return Transcription(robot, funcs, gait, speed, config)
