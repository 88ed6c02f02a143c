"""Gust frequency response (Bode magnitude and phase) and the response spectra in turbulence."""

from __future__ import annotations

import numpy as np

from flexwing.plot.common import check_file, finish, new_figure, require

__all__ = ["plot_gust_response", "plot_gust_psd", "plot_tuned_gust"]

_PANELS = ("tip_uz", "tip_twist", "root_flap_moment", "root_torque")


def _title(result, case, what: str) -> str:
    case = case if case is not None else result.case
    name = (case.title if case is not None and case.title else "wing")
    return f"{name}\n{what} at U = {result.speed:g} m/s ({result.approach} equilibrium, {result.model})"


def plot_gust_response(result, *, file=None, case=None, svg: bool = False):
    """|H| (log scale) and phase of the tip displacement, tip twist and root moments per 1 m/s of
    vertical sine gust, against frequency.  Returns the Figure."""
    from flexwing.results.gust import OUTPUTS

    require(result, ("frequencies_hz", "magnitude", "phase_deg", "speed", "approach"),
            "a gust frequency response (gust_response)")
    check_file(file)
    fig = new_figure(figsize=(9.0, 6.4))
    f = result.frequencies_hz
    for i, name in enumerate(_PANELS):
        ax = fig.add_subplot(2, 2, i + 1)
        mag = result.magnitude(name)
        ax.semilogy(f, np.maximum(mag, 1e-300), color="C0", lw=1.4)
        ax.set_xlabel("frequency (Hz)")
        ax.set_ylabel(f"|H| ({OUTPUTS[name][0]})", color="C0")
        ax.grid(True, which="both", alpha=0.3)
        ax.set_title(OUTPUTS[name][1], fontsize=9)
        ph = ax.twinx()
        ph.plot(f, result.phase_deg(name), color="C1", lw=0.8, ls="--")
        ph.set_ylabel("phase (deg)", color="C1")
        ph.set_ylim(-180, 180)
        ph.set_yticks([-180, -90, 0, 90, 180])
    fig.suptitle(_title(result, case, "response to a 1 m/s vertical sine gust"), fontsize=10)
    fig.tight_layout()
    finish(fig, file, svg=svg)
    return fig


def plot_gust_psd(result, *, file=None, case=None, svg: bool = False):
    """One-sided response spectra (per Hz, log scale) in the continuous turbulence of the result,
    with each output's rms and N0 in the legend.  Returns the Figure."""
    from flexwing.results.gust import OUTPUTS

    require(result, ("frequencies_hz", "turbulence", "speed", "approach"), "a gust frequency response (gust_response)")
    check_file(file)
    t = result.turbulence
    if t is None:
        from flexwing.errors import InputError

        raise InputError("turbulence", "the result has no turbulence spectrum", hint="pass turbulence='von-karman'")
    fig = new_figure(figsize=(9.0, 6.4))
    f = result.frequencies_hz
    for i, name in enumerate(_PANELS):
        ax = fig.add_subplot(2, 2, i + 1)
        unit = OUTPUTS[name][0].split("/(")[0]
        ax.semilogy(f, np.maximum(t.psd[name], 1e-300), color="C2", lw=1.4,
                    label=f"rms {t.rms[name]:.3g} {unit}, N0 {t.n0_hz[name]:.3g} Hz")
        ax.set_xlabel("frequency (Hz)")
        ax.set_ylabel(f"PSD ({unit}^2/Hz)")
        ax.set_title(OUTPUTS[name][1], fontsize=9)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
    label = "von Kármán" if t.kind == "von-karman" else "Dryden"
    fig.suptitle(_title(result, case, f"{label} turbulence, sigma {t.sigma:g} m/s, L {t.scale:g} m"), fontsize=10)
    fig.tight_layout()
    finish(fig, file, svg=svg)
    return fig


def plot_tuned_gust(result, *, file=None, case=None, svg: bool = False):
    """Largest and smallest increments of the tip displacement, tip twist and root moments against
    the gradient H of one-minus-cosine gusts, the critical gradient marked.  Returns the Figure."""
    from flexwing.results.gust import OUTPUTS

    require(result, ("gradients", "peaks", "troughs", "critical", "speed", "approach"), "tuned gusts (tuned_gust)")
    check_file(file)
    fig = new_figure(figsize=(9.0, 6.4))
    H = result.gradients
    for i, name in enumerate(_PANELS):
        ax = fig.add_subplot(2, 2, i + 1)
        unit = OUTPUTS[name][0].split("/(")[0]
        ax.plot(H, result.peaks(name), "o-", color="C3", label="largest")
        ax.plot(H, result.troughs(name), "s--", color="C0", label="smallest")
        ax.axvline(result.critical[name], color="0.5", lw=0.8, ls=":", label=f"critical H {result.critical[name]:g} m")
        ax.axhline(0.0, color="0.7", lw=0.6)
        ax.set_xlabel("gust gradient H (m)")
        ax.set_ylabel(f"increment ({unit})")
        ax.set_title(OUTPUTS[name][1], fontsize=9)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
    fig.suptitle(_title(result, case, "one-minus-cosine gusts"), fontsize=10)
    fig.tight_layout()
    finish(fig, file, svg=svg)
    return fig
