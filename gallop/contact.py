"""Contact models of the study (SPEC 3): the friction pyramid and the plastic impact map.

One definition for the NLP (CasADi expressions), the simulator's QP (matrices) and
`verify` (which recomputes the impact independently, from pinocchio, and judges
forces against `pyramid_coefficient`).

The Coulomb cone |f_t| <= friction f_z is replaced by the four-sided pyramid inscribed
in it, |f_x|, |f_y| <= mu_p f_z with mu_p = friction / sqrt(2): every force inside the
pyramid is inside the cone, so a solution never uses more friction than the study
allows; along x or y it allows 29% less than the cone (the edges, on the diagonals,
touch the cone).

Public names: pyramid_coefficient, friction_pyramid, pyramid_edges, impact_map.
"""

import numpy as np


def pyramid_coefficient(friction):
    """mu_p of the pyramid inscribed in the cone of Coulomb coefficient `friction`."""
    return friction / np.sqrt(2.0)


def friction_pyramid(fx, fy, fz, mu_p):
    """The pyramid's four faces as rows that are <= 0 inside it.

    [fx - mu_p fz, -fx - mu_p fz, fy - mu_p fz, -fy - mu_p fz]: numbers, arrays or
    CasADi expressions (the caller stacks them). Their maximum is max(|fx|, |fy|) -
    mu_p fz; with fz >= 0 they also make the force unilateral.
    """
    return [fx - mu_p * fz, -fx - mu_p * fz, fy - mu_p * fz, -fy - mu_p * fz]


def pyramid_edges(mu_p):
    """(3, 4) edges of the pyramid at unit f_z: the forces inside it (and only those) are
    non-negative combinations of the columns, so an impulse needs bounds only."""
    return np.array([[mu_p, mu_p, -mu_p, -mu_p], [mu_p, -mu_p, mu_p, -mu_p], [1.0, 1.0, 1.0, 1.0]])


def impact_map(mass_matrix, contact_jacobian, v_minus, v_plus, impulse):
    """Residuals of the plastic impact at a touchdown, zero when it holds.

    M (v+ - v-) = J^T Lambda (the generalised momentum jump is the feet's impulse
    Lambda, N s, world frame) and J v+ = 0 (the feet in stance after the touchdown stop:
    the caller selects those rows of the second block). M (18, 18) and J (12, 18) at
    the pre-impact configuration; works on CasADi SX and numpy arrays alike.
    """
    return (mass_matrix @ (v_plus - v_minus) - contact_jacobian.T @ impulse,
            contact_jacobian @ v_plus)
