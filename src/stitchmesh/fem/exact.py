"""Exact solutions used to validate the solver: Kirsch's plate, Goodier's cavity, Lamé's cylinder.

Kirsch (1898): an infinite plate with a circular hole of radius ``a`` centred
at the origin, under a remote uniaxial tension ``σ`` along x. In polar
coordinates ``(r, θ)`` the stresses are (e.g. Timoshenko and Goodier, Theory of
Elasticity, §35)::

    σ_xx = σ [1 - a²/r² (3/2 cos 2θ + cos 4θ) + 3/2 a⁴/r⁴ cos 4θ]
    σ_yy = σ [  - a²/r² (1/2 cos 2θ - cos 4θ) - 3/2 a⁴/r⁴ cos 4θ]
    σ_xy = σ [  - a²/r² (1/2 sin 2θ + sin 4θ) + 3/2 a⁴/r⁴ sin 4θ]

and the displacements, with ``κ = 3 - 4ν`` (plane strain) or
``(3 - ν)/(1 + ν)`` (plane stress)::

    u_x = σ a / (8μ) [r/a (κ + 1) cos θ + 2 a/r ((1 + κ) cos θ + cos 3θ) - 2 a³/r³ cos 3θ]
    u_y = σ a / (8μ) [r/a (κ - 3) sin θ + 2 a/r ((1 - κ) sin θ + sin 3θ) - 2 a³/r³ sin 3θ]

The hoop stress at the hole, 90° from the load, is ``3σ``.

Goodier (1933): an infinite body with a spherical cavity of radius ``a``
centred at the origin, under a remote uniaxial tension ``σ`` along z. The
field is the uniform one plus a perturbation given by Papkovich-Neuber
potentials, ``2μ u = 4(1 - ν) ψ - ∇(x·ψ + φ)``, with ``ψ = (0, 0, D ∂_z(1/R))``
and ``φ = B/R + C ∂_z²(1/R)``; the traction-free cavity gives::

    B = -σ a³ (6 - 5ν) / (2 (7 - 5ν)),  C = -σ a⁵ / (2 (7 - 5ν)),  D = -5 σ a³ / (2 (7 - 5ν))

(derived symbolically for this module, and checked in the tests: the cavity
is traction free, the field is in equilibrium, the far field is the uniaxial
one). The stress at the equator (``z = 0``, ``R = a``) is
``σ_zz = (27 - 15ν) / (2 (7 - 5ν)) σ``: :func:`goodier_concentration`.

Lamé (1852): a thick cylinder of inner radius ``a`` and outer radius ``b``
centred on the z axis under an internal pressure ``p`` (the outside free), in
plane strain or plane stress. With ``A = p a² / (b² - a²)`` and
``B = p a² b² / (b² - a²)``::

    σ_rr = A - B / r²,   σ_θθ = A + B / r²,   σ_zz = 2 ν A (plane strain)
    u_r = (1 + ν) / E ((1 - 2ν) A r + B / r)        (plane strain)
    u_r = ((1 - ν) A r + (1 + ν) B / r) / E          (plane stress)

The hoop stress at the bore is ``p (b² + a²) / (b² - a²)``: :func:`lame_bore_hoop`.
"""

from __future__ import annotations

import numpy as np

from ..errors import ParameterError

__all__ = [
    "goodier_concentration",
    "goodier_displacement",
    "goodier_stress",
    "kirsch_displacement",
    "kirsch_stress",
    "lame_bore_hoop",
    "lame_displacement",
    "lame_stress",
]


def _points(x, dim: int) -> np.ndarray:
    x = np.asarray(x, dtype=float)
    if x.ndim != 2 or x.shape[1] < dim:
        raise ParameterError(f"x: expected shape (p, {dim}), got {x.shape}")
    return x[:, :dim]


# -- Kirsch ----------------------------------------------------------------------------
def kirsch_stress(x, a: float, sigma: float = 1.0) -> np.ndarray:
    """Kirsch's stresses at the points `x`, (p, 2) (outside the hole).

    Returns
    -------
    (p, 2, 2) float ndarray
    """
    x = _points(x, 2)
    r2 = np.einsum("pi,pi->p", x, x)
    theta = np.arctan2(x[:, 1], x[:, 0])
    q2, q4 = a * a / r2, (a * a / r2) ** 2
    c2, c4, s2, s4 = np.cos(2 * theta), np.cos(4 * theta), np.sin(2 * theta), np.sin(4 * theta)
    sxx = 1.0 - q2 * (1.5 * c2 + c4) + 1.5 * q4 * c4
    syy = -q2 * (0.5 * c2 - c4) - 1.5 * q4 * c4
    sxy = -q2 * (0.5 * s2 + s4) + 1.5 * q4 * s4
    return sigma * np.stack([np.stack([sxx, sxy], -1), np.stack([sxy, syy], -1)], -2)


def kirsch_displacement(x, a: float, sigma: float, E: float, nu: float,
                        plane: str = "strain") -> np.ndarray:
    """Kirsch's displacements at the points `x`, (p, 2): returns (p, 2).

    The displacement is zero on the axes' normal components (``u_x = 0`` on
    x = 0, ``u_y = 0`` on y = 0), the symmetry conditions of a quarter model.
    """
    x = _points(x, 2)
    mu = E / (2.0 * (1.0 + nu))
    kappa = 3.0 - 4.0 * nu if plane == "strain" else (3.0 - nu) / (1.0 + nu)
    r = np.linalg.norm(x, axis=1)
    theta = np.arctan2(x[:, 1], x[:, 0])
    ra, ar = r / a, a / r
    factor = sigma * a / (8.0 * mu)
    ux = factor * (ra * (kappa + 1) * np.cos(theta)
                   + 2 * ar * ((1 + kappa) * np.cos(theta) + np.cos(3 * theta))
                   - 2 * ar ** 3 * np.cos(3 * theta))
    uy = factor * (ra * (kappa - 3) * np.sin(theta)
                   + 2 * ar * ((1 - kappa) * np.sin(theta) + np.sin(3 * theta))
                   - 2 * ar ** 3 * np.sin(3 * theta))
    return np.stack([ux, uy], axis=1)


# -- Goodier ---------------------------------------------------------------------------
def _inverse_distance(x: np.ndarray):
    """Derivatives of ``1/R``: d1 (p, 3), d2 (p, 3, 3), d3z (p, 3, 3) = ∂_ijz,
    d4zz (p, 3, 3) = ∂_ijzz."""
    eye = np.eye(3)
    r2 = np.einsum("pi,pi->p", x, x)
    r = np.sqrt(r2)
    inv3, inv5 = 1.0 / (r * r2), 1.0 / (r * r2 * r2)
    inv7, inv9 = inv5 / r2, inv5 / (r2 * r2)
    z = x[:, 2]
    ez = eye[2]
    xx = np.einsum("pi,pj->pij", x, x)
    d1 = -x * inv3[:, None]
    d2 = 3.0 * xx * inv5[:, None, None] - eye * inv3[:, None, None]
    # ∂_ijz (1/R) = -15 x_i x_j z / R^7 + 3 (δ_ij z + δ_iz x_j + δ_jz x_i) / R^5
    sym_z = (eye[None] * z[:, None, None] + ez[None, :, None] * x[:, None, :]
             + ez[None, None, :] * x[:, :, None])
    d3z = -15.0 * xx * (z * inv7)[:, None, None] + 3.0 * sym_z * inv5[:, None, None]
    # ∂_ijzz (1/R) = 105 x_i x_j z² / R^9 - 15 (δ_ij z² + 2 δ_iz x_j z + 2 δ_jz x_i z
    #                + x_i x_j) / R^7 + 3 (δ_ij + 2 δ_iz δ_jz) / R^5
    d4zz = (105.0 * xx * (z * z * inv9)[:, None, None]
            - 15.0 * (eye[None] * (z * z)[:, None, None]
                      + 2.0 * z[:, None, None] * (ez[None, :, None] * x[:, None, :]
                                                  + ez[None, None, :] * x[:, :, None])
                      + xx) * inv7[:, None, None]
            + 3.0 * (eye + 2.0 * np.outer(ez, ez))[None] * inv5[:, None, None])
    return d1, d2, d3z, d4zz


def _goodier_constants(a: float, sigma: float, nu: float) -> tuple[float, float, float]:
    k = 2.0 * (7.0 - 5.0 * nu)
    return (-sigma * a ** 3 * (6.0 - 5.0 * nu) / k, -sigma * a ** 5 / k,
            -5.0 * sigma * a ** 3 / k)


def goodier_displacement(x, a: float, sigma: float, E: float, nu: float) -> np.ndarray:
    """Goodier's displacements at the points `x`, (p, 3): returns (p, 3)."""
    x = _points(x, 3)
    mu = E / (2.0 * (1.0 + nu))
    b, c, d = _goodier_constants(a, sigma, nu)
    d1, d2, d3z, _ = _inverse_distance(x)
    z = x[:, 2]
    grad_phi = b * d1 + c * d3z[:, :, 2] + d * (z[:, None] * d2[:, :, 2])
    grad_phi[:, 2] += d * d1[:, 2]
    u = -grad_phi
    u[:, 2] += 4.0 * (1.0 - nu) * d * d1[:, 2]
    u /= 2.0 * mu
    u += sigma / E * x * np.array([-nu, -nu, 1.0])
    return u


def goodier_stress(x, a: float, sigma: float = 1.0, nu: float = 0.3) -> np.ndarray:
    """Goodier's stresses at the points `x`, (p, 3): returns (p, 3, 3)."""
    x = _points(x, 3)
    b, c, d = _goodier_constants(a, sigma, nu)
    _, d2, d3z, d4zz = _inverse_distance(x)
    z = x[:, 2]
    ez = np.eye(3)[2]
    hessian = (b * d2 + c * d4zz
               + d * (ez[None, :, None] * d2[:, None, :, 2] + ez[None, None, :] * d2[:, :, 2, None]
                      + z[:, None, None] * d3z))
    # 2μ ∂_j u_i of the perturbation
    grad = -hessian
    grad[:, 2, :] += 4.0 * (1.0 - nu) * d * d2[:, 2, :]
    strain2mu = 0.5 * (grad + grad.swapaxes(1, 2))  # 2μ ε
    trace = np.einsum("pii->p", strain2mu)
    lam_over_2mu = nu / (1.0 - 2.0 * nu)
    stress = strain2mu + lam_over_2mu * trace[:, None, None] * np.eye(3)
    stress[:, 2, 2] += sigma
    return stress


def goodier_concentration(nu: float) -> float:
    """``σ_zz / σ`` at the cavity's equator: ``(27 - 15ν) / (2 (7 - 5ν))``."""
    return (27.0 - 15.0 * nu) / (2.0 * (7.0 - 5.0 * nu))


# -- Lamé ------------------------------------------------------------------------------
def _lame_constants(a: float, b: float, p: float) -> tuple[float, float]:
    if not 0.0 < a < b:
        raise ValueError(f"radii: expected 0 < a < b, got a = {a!r}, b = {b!r}")
    return p * a * a / (b * b - a * a), p * a * a * b * b / (b * b - a * a)


def lame_stress(x, a: float, b: float, p: float = 1.0) -> np.ndarray:
    """Lamé's in-plane stresses of the thick cylinder at the points `x`, (p, 2): (p, 2, 2).

    (In plane strain ``σ_zz = 2 ν A`` as well, see the module's notes.)
    """
    x = _points(x, 2)
    big_a, big_b = _lame_constants(a, b, p)
    r2 = np.einsum("pi,pi->p", x, x)
    unit = x / np.sqrt(r2)[:, None]
    radial = np.einsum("pi,pj->pij", unit, unit)
    # σ = σ_θθ I + (σ_rr - σ_θθ) e_r e_r
    hoop = big_a + big_b / r2
    return hoop[:, None, None] * np.eye(2) + (-2.0 * big_b / r2)[:, None, None] * radial


def lame_displacement(x, a: float, b: float, p: float, E: float, nu: float,
                      plane: str = "strain") -> np.ndarray:
    """Lamé's displacements of the thick cylinder at the points `x`, (p, 2): (p, 2)."""
    x = _points(x, 2)
    big_a, big_b = _lame_constants(a, b, p)
    r = np.linalg.norm(x, axis=1)
    if plane == "strain":
        ur = (1.0 + nu) / E * ((1.0 - 2.0 * nu) * big_a * r + big_b / r)
    else:
        ur = ((1.0 - nu) * big_a * r + (1.0 + nu) * big_b / r) / E
    return x / r[:, None] * ur[:, None]


def lame_bore_hoop(a: float, b: float, p: float = 1.0) -> float:
    """The hoop stress at the bore, ``p (b² + a²) / (b² - a²)``."""
    return p * (b * b + a * a) / (b * b - a * a)
