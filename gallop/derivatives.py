"""Exact Jacobian and Hessian of the NLP, assembled from its node structure.

The constraints are g(x) = G(x, N(x)), where N stacks the node function's outputs
(gallop.compiled: dynamics residual, foot acceleration, position and velocity) at
every node, and G is everything else. G is linear in N with constant coefficients
(the constraints select rows of N), so with C = dG/dN and P = dZ/dx, Z the node
inputs (linear in x):

    dg/dx        = G_x(x, N) + C blockdiag(J_i) P
    Hess of L    = (sigma F + lambda^T G)_xx + P^T blockdiag(H_i(mu_i)) P,  mu = C^T lambda

with J_i the node Jacobian and H_i = sum_r mu_ir Hess N_ir at node i, both from the
compiled functions, and the rest (objective, collocation, events) expanded to SX.
CasADi's own AD of the mapped compiled function is what this replaces: it seeds
forward directions through the node Jacobian, and measured on TG2 (default grid,
113 nodes) it cost 50 ms per constraint Jacobian and 137 ms per Hessian.

Public names: NodeStructure, node_structure, derivative_functions.
"""

from dataclasses import dataclass

import casadi as ca


@dataclass(frozen=True)
class NodeStructure:
    """Constant parts shared by every stage of one transcription."""

    G: ca.Function  # (x, N) -> g, expanded to SX
    C: ca.DM  # dG/dN (ng, 54 * nodes)
    P: ca.DM  # dZ/dx (78 * nodes, nx)


def node_structure(tr):
    """C, P and the expanded G of a transcription (gallop.transcription.Transcription)."""
    n_all = ca.vertcat(*[ca.vec(s) for s in tr.node_out])
    G = ca.Function("gallop_G", [tr.x, n_all], [tr.g_split]).expand()
    xs, ns = ca.SX.sym("x", tr.x.shape[0]), ca.SX.sym("N", n_all.shape[0])
    dG_dN = ca.jacobian(G(xs, ns), ns)
    if ca.depends_on(dG_dN, ca.vertcat(xs, ns)):
        raise AssertionError("constraints must be linear in the node outputs")
    z = ca.vertcat(*[ca.vec(tr.node_inputs(d, xs)) for d in range(tr.gait.n_domains)])
    P = ca.jacobian(z, xs)
    if ca.depends_on(P, xs):
        raise AssertionError("node inputs must be linear in the decision vector")
    return NodeStructure(G, ca.DM(ca.evalf(dG_dN)), ca.DM(ca.evalf(P)))


def _blocks(fun, tr, x, extra):
    """blockdiag over all nodes of fun's first output, mapped per domain."""
    out = []
    for d, n in enumerate(tr.node_counts()):
        res = fun.map(n)(tr.node_inputs(d, x), *extra(d, n))
        res = res[0] if isinstance(res, (list, tuple)) else res
        width = res.shape[1] // n
        out += ca.horzsplit(res, width)
    return ca.diagcat(*out)


def derivative_functions(tr, structure, objective):
    """Ipopt's jac_g and hess_lag (CasADi nlpsol options) for objective expression `objective`."""
    s = structure
    node = tr.funcs.node
    nx, ng = tr.x.shape[0], s.C.shape[0]
    x, p = ca.MX.sym("x", nx), ca.MX.sym("p", 0)
    lam_f, lam_g = ca.MX.sym("lam_f"), ca.MX.sym("lam_g", ng)
    F = ca.Function("gallop_F", [tr.x], [objective]).expand()

    n_val = ca.vertcat(*[ca.vec(node.map(n)(tr.node_inputs(d, x)))
                         for d, n in enumerate(tr.node_counts())])
    g = s.G(x, n_val)

    # the part of G alone, symbolic in SX (cheap, no compiled calls)
    xs, ns = ca.SX.sym("x", nx), ca.SX.sym("N", s.C.shape[1])
    sig_s, lam_s = ca.SX.sym("sigma"), ca.SX.sym("lam", ng)
    gs = s.G(xs, ns)
    G_x = ca.Function("gallop_G_x", [xs, ns], [ca.jacobian(gs, xs)])
    L_xx = ca.Function("gallop_L_xx", [xs, ns, sig_s, lam_s],
                       [ca.triu(ca.hessian(sig_s * F(xs) + ca.dot(lam_s, gs), xs)[0])])

    jac_node = node.jacobian()
    J_nodes = _blocks(jac_node, tr, x, lambda d, n: [ca.MX(54, n)])
    jac = G_x(x, n_val) + ca.mtimes(s.C, ca.mtimes(J_nodes, s.P))
    jac_g = ca.Function("nlp_jac_g", [x, p], [g, jac], ["x", "p"], ["g", "jac_g_x"])

    mu = ca.mtimes(s.C.T, lam_g)
    offsets = [0]
    for n in tr.node_counts():
        offsets.append(offsets[-1] + 54 * n)
    H_nodes = _blocks(tr.funcs.hess, tr, x, lambda d, n: [
        ca.reshape(mu[offsets[d]:offsets[d + 1]], 54, n)])
    hess = L_xx(x, n_val, lam_f, lam_g) + ca.triu(ca.mtimes(s.P.T, ca.mtimes(H_nodes, s.P)))
    hess_lag = ca.Function("nlp_hess_l", [x, p, lam_f, lam_g], [hess],
                           ["x", "p", "lam_f", "lam_g"], ["triu_hess_gamma_x_x"])
    return {"jac_g": jac_g, "hess_lag": hess_lag}
