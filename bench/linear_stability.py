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


def right_hand_side(dim, n, dx, depth, background, eta, form):
    """The model's rhs(state) and the state at rest, state = (x (N, dim), v (N, dim), A (N,))."""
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
        if form == "difference":
            gi = np.einsum("iab,ijb->ija", bt, grad)
            force = np.einsum("j,ij,ija->ia", vol, p[None, :] - p[:, None], gi)
        else:
            bbar = 0.5 * (bt[:, None] + bt[None, :])
            if form == "plain":
                bbar = np.broadcast_to(np.eye(dim), bbar.shape)
            pair = p[:, None] + p[None, :] - 2.0 * p0
            force = np.einsum("j,ij,ija->ia", vol, pair, np.einsum("ijab,ijb->ija", bbar, grad))
        return np.concatenate([v.ravel(), (-force / a[:, None]).ravel(), -a * div])

    axes = np.meshgrid(*[(np.arange(n) + 0.5) * dx] * dim, indexing="ij")
    x0 = np.stack([c.ravel() for c in axes], axis=1)
    return rhs, np.concatenate([x0.ravel(), np.zeros(count * dim), np.full(count, depth)])


def largest_eigenvalue(dim, n, dx, depth, background, eta, form, step=1e-7):
    rhs, rest = right_hand_side(dim, n, dx, depth, background, eta, form)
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
    args = parser.parse_args(argv)
    for dim, n in ((1, 40), (2, 10)):
        for form in args.forms:
            ev = largest_eigenvalue(dim, n, args.dx, args.depth, args.background,
                                    args.smoothing, form)
            print(f"{dim}D {form:10s} largest Re = {ev.real:9.3e} /s  (Im {ev.imag:8.3f})")


if __name__ == "__main__":
    main()
