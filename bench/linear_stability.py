"""Linear stability of the Riemann scheme's pressure forms on a periodic lattice at rest.

A small NumPy model of the default scheme's two central terms (docs/scheme.md, finding 9):
the depth rate -A_i div v_i with the kernel-corrected divergence (B_i = M_i^-1), and the
pressure gradient in one of three forms,

- ``symmetric``: -(1/A_i) sum_j V_j (P_i + P_j - 2 P0) B-bar_ij grad W_ij (conservative);
- ``plain``: the same with B = I;
- ``difference``: -(1/A_i) B_i^T sum_j V_j (P_j - P_i) grad W_ij (consistent).

It builds the Jacobian of the right-hand side (positions, velocities, depths) by central
differences about a lake of depth ``depth`` on a square lattice with background depth
``background``, and prints the eigenvalue of largest real part: > 0 is an instability of the
spatial scheme (a real one is static: damping slows it but cannot stop it). No dissipation,
no fourth-order terms, Wendland C2, fixed h; those only change the picture at second order.

    python bench/linear_stability.py                  # 1D and 2D, each form, 0.727 m over 0.5 m
    python bench/linear_stability.py --depth 0.5      # at the background depth: all neutral

Measured (dx = 0.05, h = 1.3 dx): in 1D every form is neutral above H0; in 2D the symmetric
form has a real eigenvalue of 6.9 /s (rows sliding against each other), the plain one 6.8 /s,
the difference form none; below H0 (0.45 m) the 1D symmetric form has one of 12 /s.

On a jittered lattice (``--jitter``, docs/scheme.md, finding 12) the lake at rest is an
equilibrium of the forms without a static part, which are compared there:

- ``coupled``: the difference form with the default's adjoint coupling
  2 (P_i - P-tilde_i) sum_j V_j B-bar_ij grad W_ij (P-tilde the Shepard mean);
- ``adjoint``: the exact negative adjoint of the divergence about the lake's own pressure,
  sum_j V_j [(P_j - P_lake) B_j + (P_i - P_lake) B_i] grad W_ij (a constant reference that
  a flow does not have);
- ``adjoint_local``: the same about the local mean P-tilde_i instead of P_lake.

    python bench/linear_stability.py --jitter 0.1 --background 0.727 \
        --forms difference coupled adjoint adjoint_local

Measured (largest real part, /s; 1D 40 particles, 2D 10 x 10; no dissipation): jitter 0.1:
difference 0.114 (1D) / 2.21 (2D, real), coupled 0.040 / 0.189, adjoint 3e-15 / 7e-15,
adjoint_local 0.238 / 0.190; jitter 0.3: difference 0.975 / 10.9, coupled 0.476 / 0.370,
adjoint_local 0.730 / 0.286.
"""

import argparse

import numpy as np

G = 9.81


def _wendland_gradient_factor(q, h, dim):
    """f'(q) / (q h^2) sigma_D / h^D for Wendland C2: grad_i W_ij = (x_i - x_j) times this."""
    a = np.clip(1.0 - 0.5 * q, 0.0, None)
    if dim == 1:
        return np.where(q < 2, (5 / 8) / h * (-3.0 * a * a) / h**2, 0.0)
    return np.where(q < 2, 7 / (4 * np.pi) / h**2 * (-5.0 * a**3) / h**2, 0.0)


def _wendland_value(q, h, dim):
    """W for Wendland C2 at q = r / h."""
    a = np.clip(1.0 - 0.5 * q, 0.0, None)
    if dim == 1:
        return np.where(q < 2, (5 / 8) / h * a**3 * (1 + 1.5 * q), 0.0)
    return np.where(q < 2, 7 / (4 * np.pi) / h**2 * a**4 * (1 + 2 * q), 0.0)


def right_hand_side(dim, n, dx, depth, background, eta, form, jitter=0.0, seed=3):
    """The model's rhs(state) and the state at rest, state = (x (N, dim), v (N, dim), A (N,)),
    on a lattice moved at random by up to ``jitter`` dx per axis."""
    count, length, h = n**dim, n * dx, eta * dx
    mass, p0 = depth * dx**dim, 0.5 * G * background**2

    def rhs(state):
        x = state[: count * dim].reshape(count, dim)
        v = state[count * dim: 2 * count * dim].reshape(count, dim)
        a = state[2 * count * dim:]
        r = x[:, None, :] - x[None, :, :]
        r -= length * np.round(r / length)
        grad = r * _wendland_gradient_factor(np.sqrt((r**2).sum(-1)) / h, h, dim)[..., None]
        vol = mass / a
        moment = -np.einsum("j,ija,ijb->iab", vol, grad, r)
        b = np.linalg.inv(moment)
        dv = np.einsum("j,ija,ijb->iab", vol, v[None, :, :] - v[:, None, :], grad)
        div = np.trace(np.einsum("iab,ibc->iac", dv, b), axis1=1, axis2=2)
        p = 0.5 * G * a**2
        bt = np.transpose(b, (0, 2, 1))
        if form in ("difference", "coupled"):
            gi = np.einsum("iab,ijb->ija", bt, grad)
            force = np.einsum("j,ij,ija->ia", vol, p[None, :] - p[:, None], gi)
            if form == "coupled":
                # equations::riemann::adjoint_coupling: 2 (P_i - P-tilde_i) G_i.
                bbar = 0.5 * (bt[:, None] + bt[None, :])
                geometric = np.einsum("j,ija->ia", vol, np.einsum("ijab,ijb->ija", bbar, grad))
                w = _wendland_value(np.sqrt((r**2).sum(-1)) / h, h, dim) * vol[None, :]
                excess = p - (w @ p) / w.sum(1)
                force = force + 2.0 * excess[:, None] * geometric
        elif form == "adjoint_local":
            # The adjoint's form about the local mean pressure instead of the lake's.
            w = _wendland_value(np.sqrt((r**2).sum(-1)) / h, h, dim) * vol[None, :]
            mean = (w @ p) / w.sum(1)
            gb = np.einsum("iab,ijb->ija", bt, grad)
            gj = np.einsum("jab,ijb->ija", bt, grad)
            force = np.einsum("j,ij,ija->ia", vol, p[None, :] - mean[:, None], gj) \
                + np.einsum("j,i,ija->ia", vol, p - mean, gb)
        elif form == "adjoint":
            # The exact negative adjoint of the divergence about the lake's own pressure.
            pl = 0.5 * G * depth**2
            gb = np.einsum("iab,ijb->ija", bt, grad)
            gj = np.einsum("jab,ijb->ija", bt, grad)
            force = np.einsum("j,ij,ija->ia", vol, (p[None, :] - pl) * np.ones((count, 1)), gj) \
                + np.einsum("j,i,ija->ia", vol, p - pl, gb)
        else:
            bbar = 0.5 * (bt[:, None] + bt[None, :])
            if form == "plain":
                bbar = np.broadcast_to(np.eye(dim), bbar.shape)
            pair = p[:, None] + p[None, :] - 2.0 * p0
            force = np.einsum("j,ij,ija->ia", vol, pair, np.einsum("ijab,ijb->ija", bbar, grad))
        return np.concatenate([v.ravel(), (-force / a[:, None]).ravel(), -a * div])

    axes = np.meshgrid(*[(np.arange(n) + 0.5) * dx] * dim, indexing="ij")
    x0 = np.stack([c.ravel() for c in axes], axis=1)
    x0 += jitter * dx * np.random.default_rng(seed).uniform(-1.0, 1.0, x0.shape)
    return rhs, np.concatenate([x0.ravel(), np.zeros(count * dim), np.full(count, depth)])


def largest_eigenvalue(dim, n, dx, depth, background, eta, form, jitter=0.0, step=1e-7):
    rhs, rest = right_hand_side(dim, n, dx, depth, background, eta, form, jitter)
    jac = np.empty((rest.size, rest.size))
    for k in range(rest.size):
        e = np.zeros(rest.size)
        e[k] = step
        jac[:, k] = (rhs(rest + e) - rhs(rest - e)) / (2 * step)
    ev = np.linalg.eigvals(jac)
    return ev[np.argmax(ev.real)]


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--depth", type=float, default=0.727, help="lake depth [m]")
    parser.add_argument("--background", type=float, default=0.5, help="H0 [m]")
    parser.add_argument("--dx", type=float, default=0.05)
    parser.add_argument("--smoothing", type=float, default=1.3, help="h / dx")
    parser.add_argument("--forms", nargs="+", default=["symmetric", "plain", "difference"])
    parser.add_argument("--jitter", type=float, default=0.0,
                        help="random offsets of up to this many dx per axis (finding 12)")
    args = parser.parse_args(argv)
    for dim, n in ((1, 40), (2, 10)):
        for form in args.forms:
            ev = largest_eigenvalue(dim, n, args.dx, args.depth, args.background,
                                    args.smoothing, form, args.jitter)
            print(f"{dim}D {form:10s} largest Re = {ev.real:9.3e} /s  (Im {ev.imag:8.3f})")


if __name__ == "__main__":
    main()
