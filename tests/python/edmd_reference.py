"""A brute-force reference for hard-disc event-driven dynamics, independent of libedmd.

No queue, no grid, no local times: at every event every pair time (over the 3 x 3 nearest
periodic images) and every wall time is recomputed from scratch with numpy, every disc is
advanced to the event, and the one earliest event is applied. Slow (O(N^2) per event) and
plainly right, which is the point. By default it computes in extended precision
(numpy.longdouble, 80-bit on x86), so its own round-off is far below the engine's and a
comparison measures the engine. Conventions as in edmd.h:

* pair collision, dx = x_j - x_i (the image in contact), dv = v_j - v_i, R = r_i + r_j:
      v_i' = v_i + (1+xi) m_j/(m_i+m_j) (dv.dx/R^2) dx,
      v_j' = v_j - (1+xi) m_i/(m_i+m_j) (dv.dx/R^2) dx;
* wall collision: v_n' = -xi_w v_n, v_t' = tangential * v_t;
* walls numbered left (x = 0), right (x = Lx), bottom (y = 0), top (y = Ly); the impulse
  booked on a wall is minus the disc's momentum change;
* virial: sum of r_ij . dp_i, r_ij = x_i - x_j at contact, dp_i the impulse on i.

The TC model is not modelled (use tc = 0).
"""

from __future__ import annotations

import math

import numpy as np


class Reference:
    def __init__(
        self,
        positions,
        velocities,
        radii,
        masses,
        box=(1.0, 1.0),
        periodic=(False, False),
        restitution=1.0,
        wall_restitution=1.0,
        wall_tangential=1.0,
        dtype=np.longdouble,
    ):
        f = self.dtype = dtype
        self.x = np.array(positions, dtype=f)
        n = self.n = len(self.x)
        self.v = np.array(velocities, dtype=f).reshape(n, 2)
        self.r = np.broadcast_to(np.asarray(radii, dtype=f), (n,)).copy()
        self.m = np.broadcast_to(np.asarray(masses, dtype=f), (n,)).copy()
        self.L = np.array(box, dtype=f)
        if np.ndim(periodic) == 0:
            periodic = (bool(periodic), bool(periodic))
        self.per = np.array([bool(periodic[0]), bool(periodic[1])])
        self.xi = f(restitution)
        self.xi_w = f(wall_restitution)
        self.tang = f(wall_tangential)
        self.t = f(0)
        self.i_idx, self.j_idx = np.triu_indices(n, 1)
        # periodic image shifts searched for pair collisions
        sx = (-1, 0, 1) if self.per[0] else (0,)
        sy = (-1, 0, 1) if self.per[1] else (0,)
        self.shifts = np.array([(a, b) for a in sx for b in sy], dtype=f) * self.L
        self.n_collisions = 0
        self.n_wall_collisions = 0
        self.collision_counts = np.zeros(n, dtype=np.int64)
        self.wall_collision_counts = np.zeros(n, dtype=np.int64)
        self.dissipated = f(0)
        self.wall_impulse = np.zeros((4, 2), dtype=f)
        self.virial = f(0)
        self.wrap()
        self.initial_kinetic_energy = self.kinetic_energy()

    # ------------------------------------------------------------------ helpers
    def wrap(self):
        for a in range(2):
            if self.per[a]:
                self.x[:, a] = np.mod(self.x[:, a], self.L[a])
                self.x[self.x[:, a] >= self.L[a], a] -= self.L[a]

    def min_image(self, d):
        d = np.array(d, dtype=self.dtype)
        for a in range(2):
            if self.per[a]:
                d[..., a] -= self.L[a] * np.round(d[..., a] / self.L[a])
        return d

    def kinetic_energy(self):
        return 0.5 * np.sum(self.m * np.sum(self.v * self.v, axis=1))

    def momentum(self):
        return np.sum(self.m[:, None] * self.v, axis=0)

    # ------------------------------------------------------------------ prediction
    def next_event(self):
        """(dt, kind, a, b): kind 'pair' (discs a < b) or 'wall' (disc a, wall b); kind None
        when nothing will ever happen."""
        best = (math.inf, None, -1, -1)
        if self.n > 1:
            i, j = self.i_idx, self.j_idx
            d0 = self.min_image(self.x[j] - self.x[i])
            dv = self.v[j] - self.v[i]
            vv = np.sum(dv * dv, axis=1)
            R = self.r[i] + self.r[j]
            t_pair = np.full(len(i), np.inf, dtype=self.dtype)
            for s in self.shifts:
                dx = d0 + s
                b = np.sum(dx * dv, axis=1)
                c = np.sum(dx * dx, axis=1) - R * R
                disc = b * b - vv * c
                ok = (b < 0) & (disc >= 0)
                t = np.full(len(b), np.inf, dtype=self.dtype)
                t[ok] = c[ok] / (-b[ok] + np.sqrt(disc[ok]))
                t[ok & (c <= 0)] = 0  # touching or overlapping by round-off while approaching
                t_pair = np.minimum(t_pair, t)
            k = int(np.argmin(t_pair))
            if t_pair[k] < best[0]:
                best = (t_pair[k], "pair", int(i[k]), int(j[k]))
        for a in range(2):
            if self.per[a]:
                continue
            va = self.v[:, a]
            xa = self.x[:, a]
            t = np.full(self.n, np.inf, dtype=self.dtype)
            neg = va < 0
            pos = va > 0
            t[neg] = (xa[neg] - self.r[neg]) / (-va[neg])
            t[pos] = (self.L[a] - self.r[pos] - xa[pos]) / va[pos]
            t = np.maximum(t, 0)
            k = int(np.argmin(t))
            if t[k] < best[0]:
                best = (t[k], "wall", k, 2 * a + (1 if va[k] > 0 else 0))
        if best[1] is not None and len(self.shifts) > 1:
            # Images beyond the 3 x 3 block are at least 1.5 L away: unreachable before the
            # event if the fastest relative motion covers less than that.
            dvv = self.v[:, None, :] - self.v[None, :, :]
            vmax = np.sqrt(np.max(np.sum(dvv * dvv, axis=2)))
            lmin = np.min(self.L[self.per])
            assert vmax * best[0] < 1.5 * lmin - 2 * np.max(self.r), "reference: box too small"
        return best

    # ------------------------------------------------------------------ dynamics
    def advance(self, dt):
        self.x += self.v * dt
        self.t += dt
        self.wrap()

    def collide_pair(self, i, j):
        dx = self.min_image(self.x[j] - self.x[i])  # at contact |dx| = R < L/2
        dv = self.v[j] - self.v[i]
        R = self.r[i] + self.r[j]
        mi, mj = self.m[i], self.m[j]
        e0 = 0.5 * (mi * self.v[i].dot(self.v[i]) + mj * self.v[j].dot(self.v[j]))
        g = (1 + self.xi) * dv.dot(dx) / (R * R) * dx
        self.v[i] = self.v[i] + mj / (mi + mj) * g
        self.v[j] = self.v[j] - mi / (mi + mj) * g
        e1 = 0.5 * (mi * self.v[i].dot(self.v[i]) + mj * self.v[j].dot(self.v[j]))
        dp_i = mi * mj / (mi + mj) * g
        self.virial += (-dx).dot(dp_i)
        self.dissipated += e0 - e1
        self.n_collisions += 1
        self.collision_counts[i] += 1
        self.collision_counts[j] += 1

    def collide_wall(self, i, wall):
        a = wall // 2
        v_old = self.v[i].copy()
        e0 = 0.5 * self.m[i] * v_old.dot(v_old)
        self.v[i, a] = -self.xi_w * v_old[a]
        self.v[i, 1 - a] = self.tang * v_old[1 - a]
        e1 = 0.5 * self.m[i] * self.v[i].dot(self.v[i])
        self.wall_impulse[wall] -= self.m[i] * (self.v[i] - v_old)
        self.dissipated += e0 - e1
        self.n_wall_collisions += 1
        self.wall_collision_counts[i] += 1

    def step(self, t_end=math.inf):
        """Apply the next event if it happens no later than t_end and return
        (time, kind, a, b); else advance every disc to t_end and return None."""
        dt, kind, a, b = self.next_event()
        if kind is None or self.t + dt > t_end:
            if math.isfinite(t_end):
                self.advance(self.dtype(t_end) - self.t)
                self.t = self.dtype(t_end)
            return None
        self.advance(dt)
        if kind == "pair":
            self.collide_pair(a, b)
        else:
            self.collide_wall(a, b)
        return (self.t, kind, a, b)

    def run_until(self, t_end):
        while self.step(t_end) is not None:
            pass

    def mean_collisions(self):
        return 2.0 * self.n_collisions / self.n


def random_discs(n, radii, box=(1.0, 1.0), periodic=(False, False), seed=0, margin=0.0):
    """Non-overlapping random centres by plain rejection (numpy only, independent of the
    library); ``margin`` keeps an extra gap between discs and from the walls."""
    rng = np.random.default_rng(seed)
    radii = np.broadcast_to(np.asarray(radii, dtype=float), (n,))
    L = np.asarray(box, dtype=float)
    if np.ndim(periodic) == 0:
        periodic = (bool(periodic), bool(periodic))
    per = np.array(periodic, dtype=bool)
    pos = np.zeros((n, 2))
    for k in range(n):
        for _attempt in range(100000):
            p = np.empty(2)
            for a in range(2):
                if per[a]:
                    p[a] = rng.uniform(0.0, L[a])
                else:
                    p[a] = rng.uniform(radii[k] + margin, L[a] - radii[k] - margin)
            d = pos[:k] - p
            for a in range(2):
                if per[a]:
                    d[:, a] -= L[a] * np.round(d[:, a] / L[a])
            if np.all(np.sum(d * d, axis=1) > (radii[:k] + radii[k] + margin) ** 2):
                break
        else:
            raise RuntimeError("random_discs: could not place the discs")
        pos[k] = p
    return pos
