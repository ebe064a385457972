"""How much of each Fourier mode's divergence one pressure step removes, on a
square lattice of spacing L: c(k) = D(k)·G(k) / L(k), with G the gradient of
eq. 5 within r_e, D the divergence of eq. 7 within r_e,div and L the PPE's
Laplacian of eq. 8 within r_e,lap (Zhang's kernel, eq. 4 of docs/METHOD.md).
The source of eq. 11 asks L p = (ρ/Δt) D u*; the correction u = u* − (Δt/ρ) G p
then leaves D u = (1 − c(k)) D u* in mode k. c = 1 removes the mode's
divergence; 0 < c < 1 removes part of it; c > 1 over-corrects it, so that its
divergence comes back with the opposite sign at the next step.

The gradient is taken in its plain form, Σ (p_j − p_i) ...: the solver's
default subtracts the neighbourhood's least pressure instead (Koshizuka's
p_min form), which is not linear and has no symbol; the reading is a guide,
not the scheme exactly. Needs numpy (docs/VALIDATION.md cites its output).

Usage: python validation/projection_symbol.py [RE DIV LAP ...]
  (triples of radii in spacings; without arguments the settings measured in
  docs/VALIDATION.md)."""
import sys

import numpy as np

DIM = 2


def weight(r, re):
    """Zhang (2012)'s kernel, 0 beyond r_e."""
    return np.where(r < re, re / (0.85 * r + 0.15 * re) - 1.0, 0.0)


def lattice(radius):
    """Offsets (x, y, r) of the lattice points within `radius`, the origin left out."""
    n = int(np.ceil(radius)) + 1
    x, y = np.meshgrid(np.arange(-n, n + 1), np.arange(-n, n + 1))
    x, y = x.ravel().astype(float), y.ravel().astype(float)
    r = np.hypot(x, y)
    keep = (r > 0) & (r < radius)
    return x[keep], y[keep], r[keep]


def symbols(re, re_div, re_lap):
    """The functions k -> G(k)/i, D(k)/i and L(k) of the three operators."""
    x, y, r = lattice(max(re, re_div, re_lap))
    n0, n0_div = weight(r, re).sum(), weight(r, re_div).sum()
    w_lap = weight(r, re_lap)
    lambda0 = (w_lap * r * r).sum() / w_lap.sum()

    def first_derivative(k, radius, n):
        s = np.sin(k[0] * x + k[1] * y) * weight(r, radius) / r**2
        return DIM / n * np.array([(s * x).sum(), (s * y).sum()])

    def gradient(k):
        return first_derivative(k, re, n0)

    def divergence(k):
        return first_derivative(k, re_div, n0_div)

    def laplacian(k):
        return 2 * DIM / (w_lap.sum() * lambda0) * ((np.cos(k[0] * x + k[1] * y) - 1) * w_lap).sum()

    return gradient, divergence, laplacian


def removed_share(re, re_div, re_lap, k):
    gradient, divergence, laplacian = symbols(re, re_div, re_lap)
    return -np.dot(divergence(k), gradient(k)) / laplacian(k)


def largest(re, re_div, re_lap, samples=60):
    """The largest c(k) over the lattice's Brillouin zone (0 < kx ≤ π, 0 ≤ ky ≤ kx) and where."""
    best = (0.0, (0.0, 0.0))
    for kx in np.linspace(0.02, np.pi, samples):
        for ky in np.linspace(0.0, kx, samples // 2):
            c = removed_share(re, re_div, re_lap, np.array([kx, ky]))
            if c > best[0]:
                best = (c, (kx, ky))
    return best


def main():
    args = [float(a) for a in sys.argv[1:]]
    if args and len(args) % 3:
        sys.exit("give the radii as triples: RE DIV LAP")
    settings = [tuple(args[i : i + 3]) for i in range(0, len(args), 3)] or [
        (2.1, 2.1, 4.0),  # the paper's radii, the defaults before 2026-12-23
        (2.1, 2.4, 4.0),
        (2.1, 2.6, 4.0),  # the defaults of 2026-12-23
        (2.1, 2.8, 4.0),
        (2.1, 3.1, 4.0),
        (2.1, 2.1, 3.1),  # the narrower Laplacian
        (3.1, 3.1, 3.1),  # W3 of the low-noise set
    ]
    along = [0.5, 1.0, 1.5, 2.0, 2.5]
    print("| r_e, r_e,div, r_e,lap (L) | largest c(k), at kL | c along the diagonal at |k|L = "
          + ", ".join(f"{a:g}" for a in along) + " |")
    print("| --- | --- | --- |")
    for re, re_div, re_lap in settings:
        c, (kx, ky) = largest(re, re_div, re_lap)
        diagonal = [removed_share(re, re_div, re_lap, a * np.array([1.0, 1.0]) / np.sqrt(2)) for a in along]
        print(f"| {re:g}, {re_div:g}, {re_lap:g} | {c:.3f} at ({kx:.2f}, {ky:.2f}) | "
              + ", ".join(f"{d:.2f}" for d in diagonal) + " |")


if __name__ == "__main__":
    main()
