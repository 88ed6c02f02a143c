"""The analyses behind the reproduction, each computed once per run and kept on disk.

Every analysis is a call of the public API (``solve_modes``, ``static_path``,
``flutter_sweep``, ``run_section``, ``lco_continuation``, ``simulate``) on a shipped case; nothing is
re-implemented here.  Results are memoised in memory and pickled under ``OUT/.cache`` (through
a temporary file and a rename), so an interrupted run continued with ``--resume`` does not
repeat a finished sweep.

Choices made here (reported in the report's notes):

- the eigenvalues of every approach are taken in the default modal Galerkin basis (30 in vacuo
  modes about each equilibrium); on the Tang & Dowell wing it gives the nodal eigenvalues to
  about 1e-6 in damping ratio and 1e-5 m/s in flutter speed.
- the incremental sweeps start at the first speed of the grid (not at U0), so a wing already
  unstable at its prestress speed shows its crossing below U0 instead of none.
"""

from __future__ import annotations

import pickle
from pathlib import Path

import numpy as np

from flexwing.io.atomic import write_bytes
from flexwing.studies.reproduce.settings import Settings

#: cases used, by role; all are shipped with flexwing
CASE_NAMES = {
    "no_store": "tang_dowell",
    "store": "tang_dowell_store",
    "naca0012": "tang_dowell_naca0012",
}
FLUTTER_CASE = "store"
POLAR = "naca6315"
N_BASIS = 30  # modes of the Galerkin basis of the stability analyses (flutter_sweep's default)


class Analyses:
    """Cases and cached analyses of one reproduction run."""

    def __init__(self, settings: Settings, cache_dir: Path | None = None):
        self.settings = settings
        self.cache_dir = Path(cache_dir) if cache_dir is not None else None
        self._memo: dict[str, object] = {}
        self._cases: dict[str, object] = {}
        self.say = lambda text: None  # progress within a piece: set by the runner

    # ---- cases --------------------------------------------------------------------------------
    def case(self, role: str, *, root_aoa_deg: float | None = None):
        """The shipped case of ``role`` (see CASE_NAMES), at this run's mesh, optionally with
        another root angle of attack."""
        key = f"{role}:{root_aoa_deg}"
        if key not in self._cases:
            from flexwing.io.case_file import load_case, set_case_value

            c = load_case(CASE_NAMES[role])
            if self.settings.elements is not None:
                c = set_case_value(c, "wing.elements", int(self.settings.elements))
            if root_aoa_deg is not None and abs(root_aoa_deg - c.flight.root_aoa_deg) > 1e-12:
                c = set_case_value(c, "flight.root_aoa_deg", float(root_aoa_deg))
            self._cases[key] = c
        return self._cases[key]

    def used_cases(self) -> dict[str, object]:
        """{file name: case} of every case loaded so far (for the report and the cases folder)."""
        out = {}
        for key, c in self._cases.items():
            role, aoa = key.split(":")
            name = CASE_NAMES[role] + ("" if aoa == "None" else f"_root{float(aoa):g}deg".replace(".", "p"))
            out[name] = c
        return out

    # ---- memo ---------------------------------------------------------------------------------
    def cached(self, key: str, compute, *, persist: bool = True):
        if key in self._memo:
            return self._memo[key]
        path = self._cache_path(key) if persist else None
        if path is not None and path.is_file():
            try:
                with open(path, "rb") as fh:
                    value = pickle.load(fh)
                self._memo[key] = value
                return value
            except Exception:  # a damaged or stale cache entry: compute again
                path.unlink(missing_ok=True)
        value = compute()
        self._memo[key] = value
        if path is not None:
            write_bytes(path, pickle.dumps(value, protocol=pickle.HIGHEST_PROTOCOL))
        return value

    def _cache_path(self, key: str) -> Path | None:
        if self.cache_dir is None:
            return None
        safe = "".join(ch if ch.isalnum() or ch in "-_." else "_" for ch in key)
        return self.cache_dir / f"{safe}.pkl"

    # ---- structure ----------------------------------------------------------------------------
    def modes(self, role: str, *, undeformed: bool = False):
        from flexwing.analysis.modal import solve_modes

        return self.cached(f"modes-{role}-{'undeformed' if undeformed else 'gravity'}",
                           lambda: solve_modes(self.case(role), n=self.settings.n_modes, undeformed=undeformed),
                           persist=False)

    def store_sweep(self):
        """[(eta, ModalResult)] with the store of the flutter case moved along the span, U = 0."""
        from flexwing.analysis.modal import solve_modes
        from flexwing.io.case_file import set_case_value

        def run():
            import warnings

            from flexwing.io.case_file import CaseWarning

            base = self.case(FLUTTER_CASE)
            out = []
            for eta in self.settings.store_etas:
                with warnings.catch_warnings():  # "the store is at the clamped root": intended at eta = 0
                    warnings.simplefilter("ignore", CaseWarning)
                    case = set_case_value(base, "store.0.eta", float(eta))
                out.append((float(eta), solve_modes(case, n=self.settings.n_modes)))
            return out

        return self.cached("store-sweep", run)

    def path(self, role: str, *, root_aoa_deg: float | None = None, linear_structure: bool = False):
        from flexwing.analysis.static import static_path

        case = self.case(role, root_aoa_deg=root_aoa_deg)
        key = f"path-{role}-{root_aoa_deg}-{'linear' if linear_structure else 'nonlinear'}"
        return self.cached(key, lambda: static_path(case, np.array(self.settings.path_speeds),
                                                    linear_structure=linear_structure), persist=False)

    def modes_along_path(self):
        """[(U, ModalResult)] in vacuo modes about the nonlinear equilibria of the flutter case."""
        from flexwing.analysis.modal import solve_modes

        def run():
            from flexwing.io.case_file import set_case_value

            # the structure alone (no air: density 0) linearised about each aeroelastic equilibrium,
            # so the prestress of the static air loads is in, their load stiffness is not
            vacuo = set_case_value(self.case(FLUTTER_CASE), "flight.density", 0.0)
            out = []
            for r in self.path(FLUTTER_CASE):
                if any(abs(r.speed - U) < 1e-9 for U in self.settings.modal_speeds) and r.converged:
                    out.append((float(r.speed), solve_modes(vacuo, n=self.settings.n_modes, about=r)))
            return out

        return self.cached("modes-along-path", run, persist=False)

    # ---- aeroelastic --------------------------------------------------------------------------
    def flutter(self, approach: str, u0: float | None = None, role: str = FLUTTER_CASE):
        from flexwing.analysis.flutter import flutter_sweep

        s = self.settings
        case = self.case(role)
        key = f"flutter-{approach}-{u0}" + ("" if role == FLUTTER_CASE else f"-{role}")
        label = approach + ("" if u0 is None else f", U0 = {u0:g} m/s")
        return self.cached(key, lambda: flutter_sweep(
            case, np.array(s.flutter_speeds), approach=approach, u0=u0, n_basis=N_BASIS, tolerance=s.flutter_tolerance,
            progress=lambda pt: self.say(f"{label}: {pt.speed:.1f} m/s")))

    @staticmethod
    def basis_note(approach: str) -> str:
        return f"{N_BASIS} in vacuo modes"

    # ---- sections -----------------------------------------------------------------------------
    def pitch_loops(self):
        from flexwing.analysis.section import HarmonicPitch, run_section
        from flexwing.studies.reproduce.paper import SECTION_INPUTS as P

        s = self.settings
        return self.cached("pitch-loops", lambda: {
            m: run_section(POLAR, HarmonicPitch(m, P["amplitude_deg"], P["k"], cycles=s.section_cycles),
                           steps_per_cycle=s.section_steps_per_cycle)
            for m in P["means_deg"]}, persist=False)

    def mexican_hat(self):
        from flexwing.analysis.section import MexicanHat, run_section
        from flexwing.studies.reproduce.paper import SECTION_INPUTS as P

        s = self.settings
        return self.cached("mexican-hat", lambda: {
            m: run_section(POLAR, MexicanHat(m, P["amplitude_deg"], tw=P["tw"], t0=P["t0"]), dt=s.section_dt)
            for m in P["means_deg"]}, persist=False)

    # ---- limit cycles by continuation ---------------------------------------------------------
    def limit_cycle_branch(self):
        """The branch of limit cycles of the post-flutter wing from its Hopf point (lco_continuation)."""
        from flexwing.analysis.periodic import lco_continuation

        s = self.settings
        case = self.case(s.lco_case)

        def step(o):
            self.say(f"orbit at {o.speed:.4f} m/s, {o.amplitude_twist_deg:.2f} deg ({'stable' if o.stable else 'unstable'})")

        return self.cached("lco-branch", lambda: lco_continuation(case, speeds=s.branch_speeds,
                                                                   max_orbits=s.branch_orbits, progress=step))

    def orbits_at(self, speeds):
        """The stable orbit of the branch at each speed (orbit_at from the nearest stable orbit;
        None where the stable part of the branch does not reach)."""
        from flexwing.analysis.periodic import orbit_at

        res = self.limit_cycle_branch()
        stable = [i for i, o in enumerate(res.orbits) if o.stable]

        def compute():
            out = {}
            for U in speeds:
                lo = min((res.orbits[i].speed for i in stable), default=np.inf)
                hi = max((res.orbits[i].speed for i in stable), default=-np.inf)
                if not (min(lo, res.hopf.speed) <= U <= hi):
                    out[float(U)] = None
                    continue
                i = min(stable, key=lambda i: abs(res.orbits[i].speed - U))
                out[float(U)] = orbit_at(res, float(U), index=i)
            return out

        return self.cached("lco-branch-orbits", compute)

    def marching_checks(self):
        """Time-marching checks of the branch (:func:`marching_checks`), computed once per run."""
        return self.cached("lco-checks", lambda: marching_checks(self, self.limit_cycle_branch()))


# ---- time-marching checks of the branch -----------------------------------------------------------
def _envelope(h, period: float):
    """(t, tip twist amplitude (deg)) per period of a history: half the range over each period."""
    t, tw = np.asarray(h.t), np.asarray(h.tip_twist_deg)
    if t.size < 3:
        return np.zeros(0), np.zeros(0)
    n = max(2, int(round(period / (t[1] - t[0]))))
    ks = range(0, t.size - n + 1, n)
    return (np.array([t[k] + 0.5 * period for k in ks]), np.array([0.5 * np.ptp(tw[k:k + n]) for k in ks]))


def _check(kind, speed, start, h, orbit, period, t_end, dt, expect):
    """One row of the checks: the run's amplitude over its first and last three periods, its
    limit-cycle measure over the second half, and the orbit it is measured against."""
    te, env = _envelope(h, period)
    first = float(np.max(env[:3])) if env.size else None
    last = float(np.max(env[-3:])) if env.size >= 3 else None
    lc = h.limit_cycle(window=0.5) if h.t.size > 10 else None
    return {"check": kind, "speed_m_s": float(speed), "start": start, "t_end_s": float(t_end), "dt_s": float(dt),
            "reached_t_s": float(h.t[-1]) if h.t.size else 0.0, "converged": bool(h.converged),
            "message": "" if h.converged else str(h.message),
            "orbit_amplitude_twist_deg": float(orbit.amplitude_twist_deg), "orbit_frequency_hz": float(orbit.frequency_hz),
            "orbit_stable": bool(orbit.stable), "orbit_floquet_max": float(orbit.floquet_max),
            "first_amplitude_twist_deg": first, "last_amplitude_twist_deg": last,
            "marching_amplitude_twist_deg": None if lc is None else float(lc.amplitude_twist_deg),
            "marching_frequency_hz": None if lc is None else float(lc.frequency_hz), "expect": expect,
            "envelope_t": te, "envelope_twist_deg": env}


def marching_checks(A: Analyses, res) -> list[dict]:
    """Time marching of the full model (``simulate``, step ``lco_dt``) as a check of the branch
    ``res``: started on the stable cycle at each of ``lco_speeds`` (``orbit_at``: the cycle must
    stay), from the static equilibrium plus ``lco_start_perturbation`` at ``lco_start_speed`` (the
    motion must move onto the stable cycle), and from just inside and just outside the unstable
    orbit nearest ``lco_threshold_speed`` (``lco_threshold_scales``: inside the motion moves
    away inwards, outside outwards).  One dict per run (:func:`_check`)."""
    from dataclasses import replace

    from flexwing.analysis.periodic import march_orbit
    from flexwing.analysis.transient import simulate

    s = A.settings
    out = []
    on = A.orbits_at(sorted(set(s.lco_speeds) | {s.lco_start_speed}))
    for U in s.lco_speeds:
        o = on.get(float(U))
        if o is None:
            continue
        A.say(f"marching on the stable cycle at {U:g} m/s")
        r = replace(res, orbits=tuple(res.orbits) + (o,))
        h = march_orbit(r, len(r.orbits) - 1, t_end=s.lco_t_end, dt=s.lco_dt)
        out.append(_check("on the stable cycle", U, "on the cycle (orbit_at)", h, o, o.period, s.lco_t_end, s.lco_dt,
                          "stays"))
    o = on.get(float(s.lco_start_speed))
    if o is not None:
        A.say(f"marching from the static equilibrium at {s.lco_start_speed:g} m/s")
        h = simulate(A.case(s.lco_case), speed=o.speed, t_end=s.lco_start_t_end, dt=s.lco_dt,
                     perturbation=s.lco_start_perturbation)
        out.append(_check("from the equilibrium", o.speed, f"static equilibrium + {s.lco_start_perturbation}", h, o,
                          o.period, s.lco_start_t_end, s.lco_dt, "towards the stable cycle"))
    unstable = [i for i, o in enumerate(res.orbits) if not o.stable]
    if unstable:
        i = min(unstable, key=lambda i: abs(res.orbits[i].speed - s.lco_threshold_speed))
        o = res.orbits[i]
        for scale, where, expect in zip(s.lco_threshold_scales, ("inside", "outside"), ("away inwards", "away outwards")):
            A.say(f"marching from {abs(1 - scale):.0%} {where} the unstable cycle at {o.speed:.4g} m/s")
            h = march_orbit(res, i, t_end=s.lco_threshold_t_end, dt=s.lco_dt, scale=scale)
            out.append(_check(f"{where} the unstable cycle", o.speed, f"{where} the cycle: deviation x {scale:g}", h, o,
                              o.period, s.lco_threshold_t_end, s.lco_dt, expect))
    return out
