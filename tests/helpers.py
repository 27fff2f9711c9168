"""Independent readers of the output files, for tests: they use numpy and the exact
analytic geometry only, never the code that wrote the files."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np


def read_csv(path: Path) -> tuple[list[str], np.ndarray]:
    with Path(path).open() as fh:
        reader = csv.reader(fh)
        header = next(reader)
        return header, np.array([[float(v) for v in row] for row in reader])


def dense_from_csv(data: np.ndarray, per: int = 10, current: tuple[float, float] = (0.0, 0.0)):
    """Re-sample a trajectory.csv with the trapezoid's interpolation: states quadratic
    (derivatives from the kinematics, plus the planner's ``current``, and the u_dot, v_dot,
    r_dot columns), tau linear. Returns times (m,), states (m, 6) and tau (m, 2)."""
    ts, xs, taus = [], [], []
    for seg in np.unique(data[:, 0]):
        d = data[data[:, 0] == seg]
        t, x, tau = d[:, 1], d[:, 2:8], d[:, 11:13]
        psi, u, v = x[:, 2], x[:, 3], x[:, 4]
        f = np.column_stack([np.cos(psi) * u - np.sin(psi) * v + current[0],
                             np.sin(psi) * u + np.cos(psi) * v + current[1],
                             x[:, 5], d[:, 8], d[:, 9], d[:, 10]])
        for k in range(len(t) - 1):
            h = t[k + 1] - t[k]
            s = np.linspace(0, h, per + 1)[:-1]
            ts.append(t[k] + s)
            xs.append(x[k] + np.outer(s, f[k]) + np.outer(s * s / (2 * h), f[k + 1] - f[k]))
            w = (s / h)[:, None]
            taus.append((1 - w) * tau[k] + w * tau[k + 1])
        ts.append(t[-1:])
        xs.append(x[-1:])
        taus.append(tau[-1:])
    return np.concatenate(ts), np.concatenate(xs), np.concatenate(taus)
