"""Static airfoil polars and the quantities the Risø dynamic stall model derives from them.

Symbols (Hansen, Gaunaa & Madsen, Risø-R-1354(EN), 2004; the seed's Eq. 7; docs/aerodynamics.md):

``alpha0``  zero-lift angle (rad); ``CLa`` lift slope (1/rad), the largest
            ``CL_st/(alpha - alpha0)`` in the attached range, so that ``f_st <= 1``;
``CD0 = CD_st(alpha0)``, ``CM0 = CM_st(alpha0)``;
``r(alpha) = CL_st / (CLa (alpha - alpha0))``, tabulated as ``r_t = CL_st/(alpha - alpha0)``;
``f_st = (2 sqrt(r) - 1)^2`` for 1/4 <= r <= 1, 1 above, 0 below (fully separated);
``CL_fs = (CL_st - CLa (alpha - alpha0) f_st) / (1 - f_st)``, evaluated in the equivalent
          removable-singularity-free form ``CLa (alpha - alpha0) (3 sqrt(r) - 1)/(4 sqrt(r))``
          (= CL_st/2 where f_st = 1, = CL_st where f_st = 0);
``x_st(f) = (CM_st - CM0)/CL_st`` along the separating branch, as a function of f.

Construction (all once, at load time):

1. The table is extended to the full circle if it does not cover it: beyond each end the
   coefficients blend C1-smoothly (smoothstep weights over ``blend_deg``) from the end value and
   slope into flat-plate values (CL = CD_max sin a cos a, CD = CD_min + (CD_max - CD_min) sin^2 a,
   CM = -CD_max sin a (1 - cos a)/4).
2. A periodic monotone cubic (PCHIP) passes through the rows.  Where rows lie on the straight
   line CLa_data (alpha - alpha0) (a linear lift range), the slope there is set to that line's, so
   straight ranges stay straight (and f_st = 1 exactly on them).
3. ``alpha0`` is the exact root of that cubic closest to 0 with rising lift; everything is then
   re-tabulated on a fine grid (every master knot, intervals split to <= 0.05 deg) over
   ``[alpha0 - pi, alpha0 + pi]``.  On that grid CL, CD, CM are the master cubic exactly and r_t is
   Hermite-interpolated from exact values and slopes; ``CLa`` is the exact maximum of r_t over the
   attached range, so r <= 1 there.
4. f_st and CL_fs are analytic in r, so ``f_st CLa (a - a0) + (1 - f_st) CL_fs = CLa (a - a0) r``
   holds to rounding and f_st lies in [0, 1] by construction; x_st is tabulated on
   f = 0, 0.01, ..., 1 and splined.

Every function accepts complex arguments (complex-step differentiation): intervals and branches
are chosen from the real part only.  Angles outside ``[alpha0 - pi, alpha0 + pi)`` are wrapped.
"""

from __future__ import annotations

import math
from functools import lru_cache
from pathlib import Path

import numpy as np

from flexwing.aero.cubic import HermiteCurves, interval_maximum, pchip_slopes
from flexwing.aero.polar_io import PolarTable, read_polar_table
from flexwing.errors import InputError

TWO_PI = 2.0 * math.pi
DATA_DIR = Path(__file__).resolve().parent.parent / "data" / "polars"
BUILTIN = {
    "naca0012": "naca0012.csv",
    "naca0012_re5e6": "naca0012_re5e6.csv",
    "naca0018": "naca0018.csv",
    "naca6315": "naca6315.csv",
}
FINE_STEP = math.radians(0.05)
ALPHA0_MARGIN_DEG = 0.5  # the zero-lift angle may lie this far beyond the end of a table
N_XST = 101


# ---------------------------------------------------------------------------------------------
# analytic maps of r (complex-safe, branch on the real part)
# ---------------------------------------------------------------------------------------------
def separation_from_r(r, *, with_sqrt: bool = False):
    """(f_st, G) with f_st = F(r) and CL_fs = CLa (alpha - alpha0) G(r); with ``with_sqrt`` also
    sqrt(f_st) = 2 sqrt(r) - 1 (clipped like f_st), which stays analytic where f_st -> 0."""
    rr = r.real
    mid = (rr > 0.25) & (rr < 1.0)
    sq = np.sqrt(np.where(mid, r, np.clip(rr, 0.25, 1.0)))
    root_f = 2.0 * sq - 1.0
    f = root_f * root_f
    g = np.where(rr <= 0.25, r, (3.0 * sq - 1.0) / (4.0 * sq))
    return (f, g, root_f) if with_sqrt else (f, g)


def _smoothstep_c(u):
    """1 at u = 0, 0 for u >= 1, zero slope at both ends (u >= 0; complex-safe)."""
    u = np.asarray(u)
    return np.where(u.real >= 1.0, 0.0, 1.0 - u * u * (3.0 - 2.0 * u))


def _bisect(f, a: float, b: float) -> float:
    """The sign change of f in [a, b] (f(a) < 0 <= f(b)) to the last bit, by bisection."""
    while True:
        m = 0.5 * (a + b)
        if m <= a or m >= b:  # a and b are adjacent floats
            return b if abs(f(b)) < abs(f(a)) else a
        if f(m) < 0.0:
            a = m
        else:
            b = m


class Polar:
    """A static polar with its Risø-model quantities (angles in rad; see the module docstring).

    Use :func:`load_polar`.  Public attributes: ``name``, ``source``, ``provenance``,
    ``alpha0``, ``CLa``, ``CD0``, ``CM0``, ``alpha_stall`` (angle of the lift maximum above
    alpha0), ``cl_max``, ``attached_range`` (rad), ``data_range`` (rad), ``notes``.
    """

    analytic = False

    def __init__(self, alpha_deg, cl, cd=None, cm=None, *, name: str = "polar", source: str = "",
                 provenance=(), lines=None, cd_max: float = 1.8, blend_deg: float = 20.0):
        alpha_deg = np.asarray(alpha_deg, dtype=float)
        n = alpha_deg.size
        cl = np.asarray(cl, dtype=float)
        cd = np.zeros(n) if cd is None else np.asarray(cd, dtype=float)
        cm = np.zeros(n) if cm is None else np.asarray(cm, dtype=float)
        self.name = name
        self.source = source or name
        self.provenance = tuple(provenance)
        self.notes = tuple(p for p in self.provenance if "assumed by flexwing" in p)
        self._lines = np.arange(1, n + 1) if lines is None else np.asarray(lines)
        if n < 4 or cl.shape != (n,) or cd.shape != (n,) or cm.shape != (n,):
            raise InputError(self._where(n - 1), "a polar needs four or more rows of alpha, cl, cd, cm")
        for key, arr in (("alpha_deg", alpha_deg), ("cl", cl), ("cd", cd), ("cm", cm)):
            bad = np.nonzero(~np.isfinite(arr))[0]
            if bad.size:
                raise InputError(self._where(bad[0]), f"{key} is not finite", value=arr[bad[0]])
        bad = np.nonzero(np.diff(alpha_deg) <= 0)[0]
        if bad.size:
            raise InputError(self._where(bad[0] + 1), "alpha must increase strictly", value=alpha_deg[bad[0] + 1])
        self.alpha_deg_data = alpha_deg
        self.cl_data, self.cd_data, self.cm_data = cl, cd, cm
        a = np.radians(alpha_deg)
        self.data_range = (float(a[0]), float(a[-1]))
        self.cd_max = float(cd_max)
        self._build(a, cl, cd, cm, math.radians(blend_deg))

    # -- helpers ---------------------------------------------------------------------------
    def _where(self, row: int) -> str:
        row = int(np.clip(row, 0, len(self._lines) - 1))
        return f"{self.source}:{int(self._lines[row])}"

    def _flat_plate(self, a, cd_min):
        s, c = np.sin(a), np.cos(a)
        cn = self.cd_max * s
        return cn * c, cd_min + (self.cd_max - cd_min) * s * s, -0.25 * cn * (1.0 - c)

    # -- construction ----------------------------------------------------------------------
    def _build(self, a, cl, cd, cm, blend):
        span = a[-1] - a[0]
        if span > TWO_PI + 1e-9:
            raise InputError(self._where(len(a) - 1), "alpha must lie within [-180, 180] deg")
        Y = np.stack([cl, cd, cm], axis=1)
        if abs(span - TWO_PI) <= 1e-9:  # full circle given: the last row repeats the first
            if np.max(np.abs(Y[-1] - Y[0])) > 1e-6:
                raise InputError(self._where(len(a) - 1),
                                 "the rows at -180 and 180 deg must agree (a polar is periodic)",
                                 value=Y[-1].tolist())
            X, Y = a[:-1], Y[:-1]
            D = np.stack([pchip_slopes(X, Y[:, j], period=TWO_PI) for j in range(3)], axis=1)
        else:
            X, Y, D_gap = self._extend(a, Y, blend)
            D = np.stack([pchip_slopes(X, Y[:, j], period=TWO_PI) for j in range(3)], axis=1)
            D[len(a):] = D_gap  # the extension's own (exact) slopes
            for j in range(3):  # the table's end slopes, which the extension continues
                ends = pchip_slopes(a, Y[:len(a), j])
                D[0, j], D[len(a) - 1, j] = ends[0], ends[-1]
        Xc = np.append(X, X[0] + TWO_PI)
        master = lambda Dm: HermiteCurves(Xc, np.vstack([Y, Y[:1]]), np.vstack([Dm, Dm[:1]]), period=TWO_PI)
        alpha0 = self._zero_lift(master(D))
        # keep straight lift ranges through alpha0 straight (f_st = 1 exactly on them)
        for _ in range(2):
            D = self._straighten(X, Y[:, 0], D, alpha0)
            alpha0 = self._zero_lift(master(D), near=alpha0)
        lo, hi = self.data_range
        margin = math.radians(ALPHA0_MARGIN_DEG)
        if not (lo - margin <= alpha0 <= hi + margin):
            cl = Y[:len(a), 0]
            falling = np.flatnonzero((cl[:-1] > 0.0) & (cl[1:] <= 0.0))
            if falling.size:  # the table's lift crosses zero, but downwards: not a zero-lift angle
                k = int(falling[0])
                raise InputError(self._where(k), f"the lift falls through zero between {math.degrees(a[k]):g} and "
                                 f"{math.degrees(a[k + 1]):g} deg (cl {cl[k]:g} to {cl[k + 1]:g}): at the "
                                 "zero-lift angle cl must rise with alpha", value=float(cl[k]),
                                 hint="check the sign of alpha and of cl, and the order of the columns")
            row = 0 if alpha0 < lo else len(self._lines) - 1
            raise InputError(self._where(row),
                             f"the table ({math.degrees(lo):g} .. {math.degrees(hi):g} deg) does not reach the "
                             f"zero-lift angle (about {math.degrees(alpha0):.2f} deg)",
                             hint="extend the table through the angle where cl = 0")
        self.alpha0 = float(alpha0)
        self._tabulate(master(D), X)

    def _extend(self, a, Y, blend):
        """Samples (values and exact slopes) over the gap (a[-1], a[0] + 2 pi): each end's value
        and slope continue and blend into flat-plate values (smoothstep weights)."""
        gap = TWO_PI - (a[-1] - a[0])
        width = min(blend, 0.5 * gap)
        n_s = max(2, int(math.ceil(gap / math.radians(2.0))))
        s = np.linspace(0.0, gap, n_s + 1)[1:-1]
        slopes = np.stack([pchip_slopes(a, Y[:, j]) for j in range(3)], axis=1)
        cd_min = float(np.min(Y[:, 1]))
        step = 1e-30

        def fp(alpha):
            return np.stack(self._flat_plate(alpha, cd_min), axis=-1)

        def dfp(alpha):
            return fp(alpha + 1j * step).imag / step

        def blend_at(sv):
            sv = np.asarray(sv, dtype=complex)
            s_lo = sv - gap  # signed distance from the lower end (negative)
            val = fp(a[-1] + sv)
            val = val + _smoothstep_c(sv / width)[:, None] * (Y[-1] - fp(a[-1]))
            val = val + (sv * _smoothstep_c(sv / width))[:, None] * (slopes[-1] - dfp(a[-1]))
            val = val + _smoothstep_c(-s_lo / width)[:, None] * (Y[0] - fp(a[0]))
            val = val + (s_lo * _smoothstep_c(-s_lo / width))[:, None] * (slopes[0] - dfp(a[0]))
            return val

        vals = blend_at(s).real
        ders = blend_at(s + 1j * step).imag / step
        return np.concatenate([a, a[-1] + s]), np.vstack([Y, vals]), ders

    @staticmethod
    def _zero_lift(master: HermiteCurves, near: float = 0.0) -> float:
        """Root of the lift cubic with rising lift, closest to ``near``."""
        x = master.x
        c0, c1, c2, c3 = master.interval_coefficients(0)
        y = master.y[:, 0]  # knot values (the cubic's end value can differ by rounding)
        y0, y1 = y[:-1], y[1:]
        cand = np.nonzero((y0 < 0.0) & (y1 >= 0.0) | (y0 == 0.0) & (y1 > 0.0))[0]
        roots = []
        for i in cand:
            cubic = lambda t, i=i: c0[i] + t * (c1[i] + t * (c2[i] + t * c3[i]))
            if y0[i] == 0.0:
                t = 0.0
            elif cubic(1.0) <= 0.0:
                t = 1.0
            else:
                t = _bisect(cubic, 0.0, 1.0)
            roots.append(x[i] + t * (x[i + 1] - x[i]))
        if not roots:
            raise InputError("polar", "the lift coefficient never rises through zero",
                             hint="check the sign convention of cl and alpha")
        roots = np.array(roots)
        wrapped = roots - TWO_PI * np.round((roots - near) / TWO_PI)
        return float(wrapped[np.argmin(np.abs(wrapped - near))])

    @staticmethod
    def _window_order(X, alpha0):
        xw = X - TWO_PI * np.floor((X - (alpha0 - math.pi)) / TWO_PI)
        return xw, np.argsort(xw)

    @classmethod
    def _attached_knots(cls, xs, ys, alpha0):
        """Indices (in window order) of the knots of the rising lift range around alpha0."""
        j = int(np.searchsorted(xs, alpha0))
        up = j
        while up + 1 < len(xs) and ys[up + 1] > ys[up]:
            up += 1
        down = j - 1 if j > 0 else 0
        while down - 1 >= 0 and ys[down - 1] < ys[down]:
            down -= 1
        return down, up

    def _straighten(self, X, cl, D, alpha0):
        xw, order = self._window_order(X, alpha0)
        xs, ys = xw[order], cl[order]
        down, up = self._attached_knots(xs, ys, alpha0)
        dz = xs[down:up + 1] - alpha0
        ok = np.abs(dz) > 1e-6
        if not ok.any():
            return D
        rt = np.where(ok, ys[down:up + 1] / np.where(ok, dz, 1.0), -np.inf)
        cla = np.max(rt)
        on_ray = ok & (rt >= cla * (1.0 - 1e-9))
        # a knot on the line needs neighbours on it too (a straight range, not a single point)
        idx = np.nonzero(on_ray)[0]
        D = D.copy()
        straight = []
        for i in idx:
            left = i - 1 >= 0 and (on_ray[i - 1] or not ok[i - 1])
            right = i + 1 < len(on_ray) and (on_ray[i + 1] or not ok[i + 1])
            if left or right:
                D[order[down + i], 0] = cla
                straight.append(down + i)
        if not straight:
            return D
        # the cubic next to each end of the straight range stays below the line if the slope at
        # its far knot is >= 3 s - 2 CLa (s: the interval's secant); raise it to that where the
        # next interval allows it without overshoot (slope <= 3 x its secant)
        secant = np.diff(ys) / np.diff(xs)
        for end, far, nxt in ((max(straight), max(straight) + 1, max(straight) + 1),
                              (min(straight), min(straight) - 1, min(straight) - 2)):
            if not (0 <= far < len(xs)):
                continue
            s = secant[min(end, far)]
            need = 3.0 * s - 2.0 * cla
            k = order[far]
            if D[k, 0] < need:
                s_next = secant[nxt] if 0 <= nxt < len(secant) else need / 3.0
                if s_next > 0:
                    D[k, 0] = min(need, 3.0 * s_next)
        return D

    def _tabulate(self, master: HermiteCurves, X):
        a0 = self.alpha0
        xw, _ = self._window_order(X, a0)
        knots = np.unique(np.concatenate([xw, [a0 - math.pi, a0 + math.pi]]))
        knots = knots[(knots >= a0 - math.pi) & (knots <= a0 + math.pi)]
        knots = knots[np.concatenate([[True], np.diff(knots) > 1e-9])]
        knots[-1] = a0 + math.pi
        h = np.diff(knots)
        m = np.maximum(1, np.ceil(h / FINE_STEP - 1e-9).astype(int))
        pieces = [knots[i] + h[i] * np.arange(m[i]) / m[i] for i in range(len(h))]
        x = np.concatenate(pieces + [knots[-1:]])
        # r_t = CL/(alpha - alpha0) varies fastest next to alpha0: grade the grid towards it
        # (spacing <= 1/5 of the distance), keeping clear of the master knots
        offsets = 1e-4 * 1.25 ** np.arange(int(np.log(FINE_STEP / 1e-4) / np.log(1.25)) + 1)
        graded = np.concatenate([[a0], a0 - offsets, a0 + offsets])
        near_knot = np.min(np.abs(graded[:, None] - knots[None, :]), axis=1) < 2e-5
        x = np.union1d(x, graded[~near_knot])
        fixed = np.isin(x, knots)
        gap_ok = np.concatenate([[True], np.diff(x) > 2e-5])
        x = x[gap_ok | fixed]
        vals = master(x)
        ders = master(x, derivative=True)
        cl, dcl = vals[:, 0], ders[:, 0]
        dz = x - a0
        tiny = np.abs(dz) < 1e-6
        safe = np.where(tiny, 1.0, dz)
        rt = np.where(tiny, dcl, cl / safe)
        # at alpha0 the slope of r_t is cl''/2 (mean of both sides, should alpha0 be a knot)
        d2 = 0.5 * (master.second_derivative(x - 1e-12)[:, 0] + master.second_derivative(x + 1e-12)[:, 0])
        drt = np.where(tiny, 0.5 * d2, (dcl * safe - cl) / safe ** 2)
        period = TWO_PI
        self._x = x
        self._static = HermiteCurves(x, np.stack([rt, vals[:, 1], vals[:, 2]], axis=1),
                                     np.stack([drt, ders[:, 1], ders[:, 2]], axis=1), period=period)
        self._cl = HermiteCurves(x, cl, dcl, period=period)
        self._rt = HermiteCurves(x, rt, drt, period=period)
        self._cd = HermiteCurves(x, vals[:, 1], ders[:, 1], period=period)
        self._cm = HermiteCurves(x, vals[:, 2], ders[:, 2], period=period)
        # attached range: lift rising on both sides of alpha0
        j0 = int(np.searchsorted(x, a0, side="right")) - 1
        rising = np.diff(cl) > 0.0
        up = j0 + 1
        while up < len(rising) and rising[up]:
            up += 1
        down = j0
        while down - 1 >= 0 and rising[down - 1]:
            down -= 1
        self.attached_range = (float(x[down]), float(x[up]))
        self.alpha_stall = float(x[up])
        self.cl_max = float(cl[up])
        cla = interval_maximum(self._rt, down, up)
        if not cla > 0.0:
            raise InputError(self._where(0), "the lift slope at the zero-lift angle is not positive")
        self.CLa = float(cla)
        self.CD0 = float(self._cd(a0))
        self.CM0 = float(self._cm(a0))
        self._tabulate_xst(x, cl, vals[:, 2], rt)

    def _tabulate_xst(self, x, cl, cm, rt):
        """x_st(f) on the separating branch above alpha0: from the upper end of the f_st = 1
        range (or the largest f_st) along the running minimum of f_st, inverted to a function
        of f and tabulated on f = 0, 0.01, ..., 1."""
        a0 = self.alpha0
        sel = (x >= a0) & (x <= self.alpha_stall + math.pi / 2)
        xs, cls, cms = x[sel], cl[sel], cm[sel]
        f, _ = separation_from_r(rt[sel] / self.CLa)
        grid = np.linspace(0.0, 1.0, N_XST)
        in_attached = xs <= self.alpha_stall
        full = np.nonzero(in_attached & (f >= 1.0 - 1e-9))[0]
        j1 = int(full[-1]) if full.size else int(np.argmax(np.where(in_attached, f, -1.0)))
        fmin = np.minimum.accumulate(f[j1:])
        drop = np.nonzero(np.diff(fmin) < 0.0)[0] + 1
        keep = np.concatenate([[0], drop]) + j1
        fb = np.minimum.accumulate(f[j1:])[keep - j1]
        xb = (cms[keep] - self.CM0) / np.where(np.abs(cls[keep]) > 1e-9, cls[keep], np.nan)
        good = np.isfinite(xb)
        fb, xb = fb[good], xb[good]
        self.separation_onset = float(xs[j1]) if drop.size else None
        if fb.size < 2:
            self._xst = HermiteCurves(grid, np.full(N_XST, xb[0] if xb.size else 0.0), np.zeros(N_XST))
            return
        fb, xb = fb[::-1], xb[::-1]  # increasing f
        g = grid[(grid >= fb[0]) & (grid <= fb[-1])]
        g = np.unique(np.concatenate([[fb[0]], g, [fb[-1]]]))
        g = g[np.concatenate([[True], np.diff(g) > 1e-6])]
        xg = np.interp(g, fb, xb)
        self._xst = HermiteCurves(g, xg, pchip_slopes(g, xg) if g.size > 2 else np.full(g.size, (xg[-1] - xg[0]) / (g[-1] - g[0])))

    # -- static coefficients -----------------------------------------------------------------
    def cl(self, alpha):
        """Static lift coefficient CL_st(alpha) (alpha in rad, any shape, real or complex)."""
        return self._cl(alpha)

    def cd(self, alpha):
        """Static drag coefficient CD_st(alpha)."""
        return self._cd(alpha)

    def cm(self, alpha):
        """Static quarter-chord moment coefficient CM_st(alpha), nose-up positive."""
        return self._cm(alpha)

    def _wrap(self, alpha):
        alpha = np.asarray(alpha)
        return alpha - TWO_PI * np.floor((alpha.real - (self.alpha0 - math.pi)) / TWO_PI)

    # -- separation quantities ---------------------------------------------------------------
    def f_st(self, alpha):
        """Static separation point f_st(alpha) in [0, 1] (1 attached, 0 fully separated)."""
        f, _ = separation_from_r(self._rt(alpha) / self.CLa)
        return f

    def cl_fs(self, alpha):
        """Fully separated lift CL_fs(alpha) (CL_st/2 where f_st = 1, CL_st where f_st = 0)."""
        _, g = separation_from_r(self._rt(alpha) / self.CLa)
        return self.CLa * (self._wrap(alpha) - self.alpha0) * g

    def x_st(self, f):
        """Centre-of-pressure arm x_st(f) = (CM_st - CM0)/CL_st on the separating branch."""
        return self._xst(f)

    def static_terms(self, alpha):
        """(f_st, CL_fs, CD_st, CM_st, sqrt(f_st)) at ``alpha`` with one table look-up (model kernels)."""
        alpha = np.asarray(alpha)
        v = self._static(alpha)
        aw = self._wrap(alpha)
        f, g, root_f = separation_from_r(v[..., 0] * (1.0 / self.CLa), with_sqrt=True)
        return f, self.CLa * (aw - self.alpha0) * g, v[..., 1], v[..., 2], root_f

    # -- checks used by the models ------------------------------------------------------------
    @property
    def reaches_stall(self) -> bool:
        """True if the table's rows go beyond the lift maximum above alpha0."""
        return self.data_range[1] > self.alpha_stall + 1e-9

    def require_stall(self, model: str) -> None:
        if not self.reaches_stall:
            raise InputError(self._where(len(self._lines) - 1),
                             f"the {model} model needs a polar that reaches stall: the table ends at "
                             f"{math.degrees(self.data_range[1]):g} deg, before the lift maximum",
                             hint="extend the table past the angle of maximum cl")

    def summary(self) -> dict:
        """The derived quantities in plain numbers (degrees where named so)."""
        return {
            "name": self.name, "source": self.source,
            "alpha0_deg": math.degrees(self.alpha0), "CLa_per_rad": self.CLa,
            "CLa_per_deg": self.CLa * math.pi / 180.0, "CD0": self.CD0, "CM0": self.CM0,
            "alpha_stall_deg": math.degrees(self.alpha_stall), "cl_max": self.cl_max,
            "attached_range_deg": [math.degrees(v) for v in self.attached_range],
            "data_range_deg": [math.degrees(v) for v in self.data_range],
            "separation_onset_deg": (None if self.separation_onset is None
                                     else math.degrees(self.separation_onset)),
            "provenance": list(self.provenance),
        }

    def __repr__(self) -> str:
        return (f"Polar({self.name!r}, alpha0={math.degrees(self.alpha0):.3f} deg, "
                f"CLa={self.CLa:.4f}/rad, CD0={self.CD0:.4f}, CM0={self.CM0:.4f})")


class FlatPlatePolar(Polar):
    """Thin-airfoil flat plate: CL = 2 pi alpha, CD = CM = 0, attached everywhere (f_st = 1)."""

    analytic = True

    def __init__(self):
        self.name = self.source = "flat_plate"
        self.provenance = ("Analytic thin-airfoil theory: CL = 2 pi alpha, CD = CM = 0 (no stall).",)
        self.notes = ()
        self.alpha0, self.CLa, self.CD0, self.CM0 = 0.0, TWO_PI, 0.0, 0.0
        self.data_range = (-math.pi, math.pi)
        self.attached_range = (-math.inf, math.inf)
        self.alpha_stall = math.inf
        self.cl_max = math.inf
        self.separation_onset = None
        self._lines = np.array([0])
        self.cd_max = 0.0

    def cl(self, alpha):
        return TWO_PI * np.asarray(alpha)

    def cd(self, alpha):
        return np.zeros_like(np.asarray(alpha, dtype=np.result_type(alpha, float)))

    cm = cd

    def f_st(self, alpha):
        return np.ones_like(np.asarray(alpha, dtype=np.result_type(alpha, float)))

    def cl_fs(self, alpha):
        return math.pi * np.asarray(alpha)

    def x_st(self, f):
        return np.zeros_like(np.asarray(f, dtype=np.result_type(f, float)))

    def static_terms(self, alpha):
        alpha = np.asarray(alpha)
        zero = np.zeros_like(alpha, dtype=np.result_type(alpha, float))
        return zero + 1.0, math.pi * alpha, zero, zero, zero + 1.0

    def _wrap(self, alpha):
        return np.asarray(alpha)

    @property
    def reaches_stall(self) -> bool:
        return True  # analytic: attached everywhere by definition, nothing to reach

    def summary(self) -> dict:
        out = {"name": self.name, "source": self.source, "alpha0_deg": 0.0, "CLa_per_rad": TWO_PI,
               "CLa_per_deg": TWO_PI * math.pi / 180.0, "CD0": 0.0, "CM0": 0.0, "alpha_stall_deg": None,
               "cl_max": None, "attached_range_deg": None, "data_range_deg": None,
               "separation_onset_deg": None, "provenance": list(self.provenance)}
        return out

    def __repr__(self) -> str:
        return "FlatPlatePolar()"


def polar_from_table(table: PolarTable, *, name: str | None = None, **options) -> Polar:
    return Polar(table.alpha_deg, table.cl, table.cd, table.cm, name=name or Path(table.path).stem,
                 source=table.path, provenance=table.provenance, lines=table.lines, **options)


@lru_cache(maxsize=32)
def _load_file(path: str, mtime: float, size: int, name: str | None) -> Polar:
    return polar_from_table(read_polar_table(path), name=name)


def builtin_names() -> tuple[str, ...]:
    return tuple(BUILTIN) + ("flat_plate",)


def load_polar(source) -> Polar:
    """A :class:`Polar` from a built-in name (``naca0012``, ``naca0012_re5e6``, ``naca0018``,
    ``naca6315``, ``flat_plate``) or the path of a polar file (CSV or whitespace ``.dat`` with a header)."""
    if isinstance(source, Polar):
        return source
    text = str(source)
    key = text.strip().lower()
    if key in ("flat_plate", "flat-plate", "flatplate"):
        return FlatPlatePolar()
    if key in BUILTIN:
        path, name = DATA_DIR / BUILTIN[key], key
    else:
        path, name = Path(text).expanduser(), None
        if not path.is_file():
            raise InputError("airfoil", f"{text!r} is neither a built-in airfoil nor a polar file", value=text,
                             hint="built-in: " + ", ".join(builtin_names()) + "; or the path of a CSV/.dat polar")
    st = path.stat()
    return _load_file(str(path), st.st_mtime, st.st_size, name)


def blend_polars(a: Polar, b: Polar, w: float) -> Polar:
    """The polar ``(1 - w) a + w b``: the two polars' CL, CD and CM blended at every angle of
    their tables (within the range both cover) and processed like any polar, so that the Risø
    quantities are those of the blend.  ``w`` = 0 gives ``a``, 1 gives ``b``."""
    w = float(w)
    if not 0.0 <= w <= 1.0:
        raise InputError("blend", f"the weight must be in [0, 1], got {w}", value=w)
    if w == 0.0 or a is b:
        return a
    if w == 1.0:
        return b
    return _blend(a, b, round(w, 12))


@lru_cache(maxsize=256)
def _blend(a: Polar, b: Polar, w: float) -> Polar:
    for p in (a, b):
        if p.analytic:
            raise InputError("airfoil", f"{p.name} is analytic and cannot be blended with another polar",
                             value=p.name, hint="give both stations tabulated polars, or the same airfoil")
    lo = max(a.alpha_deg_data[0], b.alpha_deg_data[0])
    hi = min(a.alpha_deg_data[-1], b.alpha_deg_data[-1])
    if hi - lo < 5.0:
        raise InputError("airfoil", f"the polars {a.name} and {b.name} share only {max(hi - lo, 0):.3g} deg of "
                         "angle of attack: too little to blend", hint="give polars that cover the same angles")
    grid = np.union1d(a.alpha_deg_data, b.alpha_deg_data)
    grid = grid[(grid >= lo) & (grid <= hi)]
    x = np.radians(grid)
    cl = (1 - w) * np.asarray(a.cl(x)).real + w * np.asarray(b.cl(x)).real
    cd = (1 - w) * np.asarray(a.cd(x)).real + w * np.asarray(b.cd(x)).real
    cm = (1 - w) * np.asarray(a.cm(x)).real + w * np.asarray(b.cm(x)).real
    name = f"{a.name}+{b.name}@{w:g}"
    return Polar(grid, cl, cd, cm, name=name, source=name,
                 provenance=(f"blend {1 - w:g} x {a.name} + {w:g} x {b.name} by flexwing (spanwise stations)",),
                 cd_max=(1 - w) * a.cd_max + w * b.cd_max)
