"""Per-node NLP functions, compiled once with gcc and cached on disk.

The NLP's nonlinear parts are two small functions evaluated at every node and event:

    node(z)   z = [q, v, a, u, f] (78)  -> [dynamics residual (18), foot acceleration (12),
                                            foot position (12), foot velocity (12)]
    hess(z, mu) mu (54)                 -> Hessian (78, 78) of mu . node(z)
    impact(z) z = [q, v-, v+, Lambda] (66) -> [M (v+ - v-) - J^T Lambda (18), J v+ (12)]
                                            (gallop.contact.impact_map)

node is generated as C with its Jacobian and reverse derivative, and hess beside it
(gallop.derivatives assembles the NLP's Hessian from it: 100k instructions against
186k for the Jacobian of the reverse derivative, which also carries J^T). The
Jacobian's dynamics rows are gallop.rnea_derivatives' analytic ones (17,700
instructions against 30,860 for CasADi's AD of the recursion), the foot rows AD. All
are compiled
into a shared library named by a hash of the model and CasADi's version, and mapped
over the nodes by the transcription. With compile off, the same SX functions are
used uncompiled.

Public names: NODE_OUT, NodeFunctions, node_functions, compile_library,
residual_jacobian_function.
"""

import hashlib
import logging
import os
import subprocess
import tempfile
from dataclasses import dataclass
from pathlib import Path

import casadi as ca
import numpy as np

from gallop.contact import impact_map

log = logging.getLogger(__name__)

# row blocks of the node function's output
NODE_OUT = {"residual": slice(0, 18), "foot_acc": slice(18, 30), "foot_pos": slice(30, 42),
            "foot_vel": slice(42, 54)}


@dataclass(frozen=True)
class NodeFunctions:
    node: ca.Function
    hess: ca.Function
    impact: ca.Function


def _symbolic(dyn):
    z = ca.SX.sym("z", 78)
    q, v, a, u, f = z[0:18], z[18:36], z[36:54], z[54:66], z[66:78]
    node = ca.Function("gallop_node", [z], [ca.vertcat(
        dyn.residual(q, v, a, u, f),
        ca.reshape(dyn.foot_acceleration(q, v, a), 12, 1),
        ca.reshape(dyn.foot_position(q), 12, 1),
        ca.reshape(dyn.foot_velocity(q, v), 12, 1))])
    mu = ca.SX.sym("mu", 54)
    hess = ca.Function("gallop_node_hess", [z, mu], [ca.hessian(ca.dot(mu, node(z)), z)[0]])
    w = ca.SX.sym("w", 66)
    q, vm, vp, lam = w[0:18], w[18:36], w[36:54], w[54:66]
    impact = ca.Function("gallop_impact", [w], [ca.vertcat(
        *impact_map(dyn.mass_matrix(q), dyn.foot_jacobian(q), vm, vp, lam))])
    return node, hess, impact


def residual_jacobian_function(robot, name="gallop_residual_jac"):
    """The dynamics residual's analytic Jacobian (18, 78) as an SX function of z, on the
    sparsity of CasADi's AD of the residual (the entries it adds are zero by symmetry:
    the base position's columns, among others; tests check both)."""
    from gallop.dynamics import build_dynamics
    from gallop.rnea_derivatives import residual_jacobian

    z = ca.SX.sym("z", 78)
    q, v, a, u, f = z[0:18], z[18:36], z[36:54], z[54:66], z[66:78]
    ad = ca.jacobian(build_dynamics(robot).residual(q, v, a, u, f), z)
    return ca.Function(name, [z], [ca.project(residual_jacobian(robot, q, v, a, f), ad.sparsity())])


def _node_jacobian(robot, node):
    """node.jacobian() with the residual's rows from residual_jacobian_function: the
    same name and signature, so the compiled library's one replaces CasADi's."""
    ad = node.jacobian()
    z, out = ca.SX.sym("z", 78), ca.SX.sym("out", ad.sparsity_in(1))
    J = ad(z, out)
    J = ca.vertcat(residual_jacobian_function(robot)(z), J[NODE_OUT["residual"].stop:, :])
    return ca.Function(ad.name(), [z, out], [ca.project(J, ad.sparsity_out(0))],
                       ad.name_in(), ad.name_out())


def _model_key(robot):
    m = robot.model
    parts = [ca.__version__, CODEGEN_REVISION, str(robot.foot_frame_ids)]
    for i in range(1, m.njoints):
        parts += [m.joints[i].shortname(), np.round(m.jointPlacements[i].homogeneous, 12).tobytes().hex(),
                  np.round(m.inertias[i].toDynamicParameters(), 12).tobytes().hex()]
    for fid in robot.foot_frame_ids.values():
        parts.append(np.round(m.frames[fid].placement.homogeneous, 12).tobytes().hex())
    parts.append(str(m.gravity.linear))
    if np.any(m.armature):  # only then, so the rigid model's cached libraries stay valid
        parts.append(np.round(m.armature, 12).tobytes().hex())
    return hashlib.sha256("|".join(parts).encode()).hexdigest()[:16]


CODEGEN_REVISION = "cse-3-analytic-jac"  # part of the cache key: bump when the generated code changes


def _with_cse(fun):
    """The same SX function with common subexpressions merged (28% fewer instructions
    for the node Jacobian: 53.6k -> 38.4k; 35 against 50 us per node, mapped).

    -O2 was measured too: 27 us per node, but 12 min of gcc instead of 1 on a loaded
    machine, for every new model.
    """
    args = [ca.SX.sym(fun.name_in(i), fun.sparsity_in(i)) for i in range(fun.n_in())]
    outs = ca.cse(fun.call(args))
    return ca.Function(fun.name(), args, outs, fun.name_in(), fun.name_out())


def compile_library(functions, library):
    """Generate C for SX `functions` (common subexpressions merged) and gcc it to `library`."""
    library.parent.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(dir=library.parent) as tmp:
        cwd = os.getcwd()
        os.chdir(tmp)  # CasADi writes generated files into the working directory
        try:
            cg = ca.CodeGenerator("gallop_nlp.c")
            for f in functions:
                cg.add(_with_cse(f))
            cg.generate()
        finally:
            os.chdir(cwd)
        out = Path(tmp) / library.name
        subprocess.run(["gcc", "-fPIC", "-shared", "-O1", str(Path(tmp) / "gallop_nlp.c"),
                        "-o", str(out)], check=True, capture_output=True)
        os.replace(out, library)  # atomic: concurrent jobs never load a half-written file


def node_functions(robot, dyn, compile=True, cache_dir=".gallop-cache"):
    """The node and impact functions, compiled and cached when `compile`."""
    node, hess, impact = _symbolic(dyn)
    if not compile:
        return NodeFunctions(node, hess, impact)
    library = Path(cache_dir).resolve() / f"gallop_nlp_{_model_key(robot)}.so"
    if not library.exists():
        log.info("compiling NLP functions into %s", library)
        compile_library([node, _node_jacobian(robot, node), node.reverse(1), hess], library)
    # impact is evaluated at 4 events only; CasADi's virtual machine is fast enough there
    return NodeFunctions(ca.external("gallop_node", str(library)),
                         ca.external("gallop_node_hess", str(library)), impact)
