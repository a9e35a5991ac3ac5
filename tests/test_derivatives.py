"""The structured Jacobian and Hessian (gallop.derivatives) against CasADi's own AD
of the same NLP, compiled and uncompiled, for both objective forms."""

import casadi as ca
import numpy as np
import pytest

from gallop.compiled import node_functions
from gallop.config import REPO_ROOT, load_config, merge
from gallop.dynamics import build_dynamics
from gallop.gaits import get_gait
from gallop.robot import build_robot
from gallop.transcription import build_nlp


def _random_point(tr, rng):
    x = rng.uniform(-1, 1, tr.layout.size)
    for d in range(tr.gait.n_domains):
        x[tr.layout.index(f"T{d}")] = rng.uniform(0.03, 0.1)
    return x


@pytest.mark.parametrize("gid, power_abs, compile", [("TG2", "smooth", True), ("RGE", "slack", False)])
def test_structured_derivatives_equal_casadi_ad(gid, power_abs, compile):
    config = merge(load_config(None), {"grid": {"intervals_single": 3, "intervals_other": 2},
                                       "objective": {"power_abs": power_abs}})
    robot = build_robot(config)
    funcs = node_functions(robot, build_dynamics(robot), compile,
                           REPO_ROOT / config["solver"]["cache_dir"])
    tr = build_nlp(robot, funcs, get_gait(gid), 2.0, config)
    rng = np.random.default_rng(3)
    x, lam_g = _random_point(tr, rng), rng.normal(size=tr.lbg.size)
    ours = tr.derivatives("cot")
    g, jac = ours["jac_g"](x, [])
    hess = ours["hess_lag"](x, [], 7.0, lam_g)

    # CasADi's AD of the plain expressions; uncompiled node functions, so that its
    # Hessian does not depend on derivatives the compiled library may leave out
    plain_funcs = node_functions(robot, build_dynamics(robot), compile=False)
    ref = build_nlp(robot, plain_funcs, get_gait(gid), 2.0, config)
    sigma, lam = ca.MX.sym("sigma"), ca.MX.sym("lam", ref.g.shape[0])
    lagrangian = sigma * ref.objectives["cot"] + ca.dot(lam, ref.g)
    ad = ca.Function("ad", [ref.x, sigma, lam], [ref.g, ca.jacobian(ref.g, ref.x),
                                                 ca.triu(ca.hessian(lagrangian, ref.x)[0])])
    g_ref, jac_ref, hess_ref = ad(x, 7.0, lam_g)

    assert np.allclose(np.array(g), np.array(g_ref), rtol=0, atol=1e-9)
    assert float(ca.mmax(ca.fabs(jac - jac_ref))) <= 1e-9 * max(1.0, float(ca.mmax(ca.fabs(jac_ref))))
    assert float(ca.mmax(ca.fabs(hess - hess_ref))) <= 1e-9 * float(ca.mmax(ca.fabs(hess_ref)))
    # the Hessian carries the constraints' curvature, not only the objective's
    assert float(ca.mmax(ca.fabs(hess - ours["hess_lag"](x, [], 7.0, 0 * lam_g)))) > 1.0
