"""Linear supersonic theory of a body of revolution at incidence (Tsien 1938), for boattails.

The shock-expansion method (body.py) has no tangent cone for a surface sloping *inwards*, so a
boattail's lift there can only relax towards some assumed value. Linear theory has no such gap:
the cross-flow perturbation of a body of revolution at small incidence α in a supersonic stream
(Tsien, "Supersonic flow over an inclined body of revolution", J. Aeronaut. Sci. 5, 1938;
Ashley & Landahl, *Aerodynamics of Wings and Bodies*, §6.4) is a line of supersonic doublets on
the axis,

    φ_c = αU cos θ · G(x, r),   G = (1/r)·[C + ∫ f′(ξ)·√((x − ξ)² − β²r²) dξ],

the integral over the axis ahead of the point's fore Mach cone (ξ < x − βr), β = √(M² − 1).
G satisfies β²φ_xx = φ_rr + φ_r/r + φ_θθ/r² for any f′; C/r is the two-dimensional cross-flow
doublet of an infinitely long cylinder of radius r₀ (C = r₀², no lift), which is the state ahead
of a boattail that follows a long cylinder. Tangency on the surface r = R(x) reads
∂G/∂r = −1, and the lifting pressure (the terms of C_p linear in α; the cross terms with the
axial perturbation cancel on the surface) is C_p = −2φ_x/U, so the local loading is

    Λ(x) = G_x(x, R) = (1/R)·∫ f′(ξ)·(x − ξ)/√((x − ξ)² − β²R²) dξ,
    dCNα/dx = (2π/A_ref)·R·Λ,

the same loading Λ = ½∂C_p/∂α on the windward meridian as body.py integrates. Slender-body
theory is the limit β → 0: Λ = 2R′, dCNα/dx = 2 (dA/dx)/A_ref.

Solution (Tsien's march). f′ is piecewise constant on axis segments [ξ_(k−1), ξ_k] with
ξ_k = x_k − βR(x_k), x_k evenly spaced collocation stations on the surface from the corner: the
surface point x_k feels exactly the segments 1…k, so each step solves one linear equation for the
newest segment. With f′ piecewise constant the integrals are closed forms:
∫√(u² − b²) du = ½(u√(u² − b²) − b² arcosh(u/b)) and ∫du/√(u² − b²) = arcosh(u/b), b = βr, and
every term is finite at the Mach cone. The first segment starts at the corner's own Mach cone,
ξ₀ = x₀ − βR(x₀), so the corner turns the flow at once. A pointed start (a cone from its tip,
R(x₀) = 0, C = 0) reproduces Tsien's closed-form cone,
CNα = 2/(1 + β²τ²·arcosh(1/(βτ))/√(1 − β²τ²)), τ = tan δ, to round-off (its f′ is constant);
a boattail's lift is converged to 0.2 % with 24 stations (tests).

Used for boattails only (body.py): they are where linear theory is at its best (small inward
slopes on a thick body, the flow turned by an expansion), and the nose keeps the shock-expansion
method, which is right where linear theory is not (the nose's compression). Nor is it used for
cylinders behind a nose: against NACA TN 3527's tunnel (tests/data/wind_tunnel/
tn_3527_bodies.json) this march gives the fineness-7 ogive with 10 diameters of cylinder at
Mach 3 a CNα of 2.24, falling as the cylinder lengthens, where the tunnel measured 2.85 and the
shock-expansion body gives 2.90. The upstream state of a boattail is approximated by a long
cylinder of the radius at its corner.

Units: lengths in metres, Λ per radian (dimensionless loading); vectorised over Mach.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = ["crossflow_loading", "segment_potential"]

Array = NDArray[np.float64]


def _p(u: Array, b: Array) -> Array:
    """∫_b^u √(s² − b²) ds = ½(u√(u² − b²) − b² arcosh(u/b)) for u ≥ b, else 0."""
    z = np.maximum(u / b, 1.0)
    s = np.sqrt(np.maximum(u * u - b * b, 0.0))
    return 0.5 * (u * s - b * b * np.arccosh(z))


def _a(u: Array, b: Array) -> Array:
    """∫_b^u ds/√(s² − b²) = arcosh(u/b) for u ≥ b, else 0."""
    return np.arccosh(np.maximum(u / b, 1.0))


def _s(u: Array, b: Array) -> Array:
    return np.sqrt(np.maximum(u * u - b * b, 0.0))


def segment_potential(x: ArrayLike, r: ArrayLike, xi_a: float, xi_b: float, beta: float) -> Array:
    """G(x, r) [m] of a unit f′ on the axis segment [ξ_a, ξ_b] (module docstring):
    (1/r)·∫ √((x − ξ)² − β²r²) dξ over the part of the segment ahead of the fore Mach cone of
    (x, r). Its product with cos θ solves the linearised supersonic potential equation."""
    xx = np.asarray(x, dtype=float)
    rr = np.asarray(r, dtype=float)
    b = beta * rr
    return (_p(xx - xi_a, b) - _p(np.maximum(xx - xi_b, 0.0), b)) / rr


def crossflow_loading(
    x: ArrayLike, radius: ArrayLike, mach: ArrayLike, cylinder_radius: float
) -> Array:
    """Linear-theory loading Λ(x) = ½∂C_p/∂α [1/rad] on the surface stations ``x`` [m] of radius
    ``radius`` [m] (x[0] the corner where the march starts; evenly spaced stations are best), at
    each supersonic Mach number: shape (len(mach), len(x)). ``cylinder_radius`` [m] is the long
    cylinder assumed ahead of x[0] (0 for a pointed start: then radius[0] must be 0). Λ at x[0]
    is that of the upstream state (0 for a cylinder; the pointed start takes its second
    station's value). Needs β·dR/dx < 1 everywhere (ValueError otherwise; boattails always
    meet it). Module docstring: method and sources."""
    xs = np.asarray(x, dtype=float)
    rs = np.asarray(radius, dtype=float)
    m = np.atleast_1d(np.asarray(mach, dtype=float))
    beta = np.sqrt(np.maximum(m * m - 1.0, 1e-12))[:, None]  # (M, 1)
    slope = np.max(np.diff(rs) / np.diff(xs)) if xs.size > 1 else 0.0
    if float(np.max(beta)) * slope >= 1.0:
        raise ValueError(
            f"linear theory needs the surface inside its own Mach cone: slope {slope:.3f} "
            f"with beta {float(np.max(beta)):.3f} gives beta*dR/dx >= 1"
        )
    n = xs.size - 1
    c = float(cylinder_radius) ** 2
    xi = xs[None, :] - beta * rs[None, :]  # (M, n+1) segment ends on the axis
    g = np.zeros((m.size, n + 1))  # f′ on segment k (k = 1…n)
    lam = np.zeros((m.size, n + 1))
    for k in range(1, n + 1):
        r = rs[k]
        b = beta * r  # (M, 1)
        u = xs[k] - xi[:, : k + 1]  # (M, k+1): distances to the segment ends, u_k = b
        j = _p(u[:, :-1], b) - _p(u[:, 1:], b)  # ∫ √ over each segment
        jr = -beta * beta * r * (_a(u[:, :-1], b) - _a(u[:, 1:], b))  # its ∂/∂r
        known_i = np.sum(g[:, 1:k] * j[:, :-1], axis=1)
        known_ir = np.sum(g[:, 1:k] * jr[:, :-1], axis=1)
        coef = -j[:, -1] / (r * r) + jr[:, -1] / r
        # ∂G/∂r = −(C + I)/r² + I_r/r = −1 on the surface.
        g[:, k] = (-1.0 + (c + known_i) / (r * r) - known_ir / r) / coef
        ix = np.sum(g[:, 1 : k + 1] * (_s(u[:, :-1], b) - _s(u[:, 1:], b)), axis=1)
        lam[:, k] = ix / r
    if c == 0.0 and n >= 1:
        lam[:, 0] = lam[:, 1]
    return lam
