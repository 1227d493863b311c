"""PNG plots of a polar (matplotlib, Agg backend): polar diagram and sail-crossover chart.

Non-converged points are left out of the curves and marked with a red cross.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from yachtsim.vpp.polar import Polar


def _plt():
    import matplotlib

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt

    return plt


def _save(plt, fig, path: str | Path) -> Path:  # noqa: ANN001
    """PNG to a temporary name, then renamed: an interrupted run leaves no half file."""
    from yachtsim.forces.files import write_atomic

    try:
        return write_atomic(path, lambda tmp: fig.savefig(tmp, format="png", dpi=110,
                                                          bbox_inches="tight"))
    finally:
        plt.close(fig)


def polar_png(p: Polar, path: str | Path) -> Path:
    """Boat speed vs TWA per TWS (starboard half): the curve through the solved points by the
    one C1 rule (:func:`vpp.vmc.polar_curve`, never over- or undershooting them), the
    solved points, beat and run optima (triangles), non-converged TWAs (red crosses); the
    radial axis in knots, the TWS legend outside the half circle."""
    from yachtsim.vpp.vmc import splined_speeds

    plt = _plt()
    fig = plt.figure(figsize=(8, 8))
    ax = fig.add_subplot(111, projection="polar")
    ax.set_theta_zero_location("N")
    ax.set_theta_direction(-1)
    ax.set_thetamin(0)
    ax.set_thetamax(180)
    cmap = plt.get_cmap("viridis")
    vmax = 0.0
    for i, t in enumerate(p.tws_kn):
        col = cmap(i / max(1, p.tws_kn.size - 1))
        a, v = splined_speeds(p, float(t), step_deg=0.5)
        if a.size:
            ax.plot(np.radians(a), v, color=col, lw=1.5, label=f"{t:g} kn")
            vmax = max(vmax, float(np.nanmax(v)))
        ok = p.converged[i]
        ax.plot(np.radians(p.twa_deg[ok]), p.speed_kn[i, ok], "o", ms=3, color=col)
        bad = ~ok
        if np.any(bad):
            ax.plot(np.radians(p.twa_deg[bad]), np.full(bad.sum(), 0.5), "x", color="red")
        if p.beat_converged[i]:
            ax.plot(np.radians(p.beat["angle_deg"][i]), p.beat["speed_kn"][i], "^", color=col,
                    ms=7, mec="k", mew=0.5)
        if p.run_converged[i]:
            ax.plot(np.radians(p.run["angle_deg"][i]), p.run["speed_kn"][i], "v", color=col,
                    ms=7, mec="k", mew=0.5)
    if vmax > 0:
        ax.set_rmax(1.08 * vmax)
    ax.set_xticks(np.radians(np.arange(0, 181, 30)))
    ax.set_ylabel("boat speed (kn)", labelpad=28)
    ax.yaxis.set_label_position("left")
    ax.set_title(f"{p.boat} polar, mode {p.mode}, sea {p.meta.get('sea', 'orc')}", pad=18)
    from matplotlib.lines import Line2D

    handles, labels = ax.get_legend_handles_labels()
    handles += [Line2D([], [], ls="", marker="^", color="grey", mec="k"),
                Line2D([], [], ls="", marker="v", color="grey", mec="k"),
                Line2D([], [], ls="", marker="o", ms=3, color="grey")]
    labels += ["beat optimum", "run optimum", "solved point"]
    if not p.converged.all():
        handles.append(Line2D([], [], ls="", marker="x", color="red"))
        labels.append("not converged")
    ax.legend(handles, labels, title="TWS", loc="center left", bbox_to_anchor=(1.02, 0.5),
              fontsize=8, title_fontsize=9, frameon=False)
    return _save(plt, fig, path)


PLOT_KINDS = ("polar", "speed-vs-tws", "heel", "trim")


def _points(p: Polar) -> dict[str, dict[str, np.ndarray]]:
    """Beat, reach (the grid TWA nearest 90 deg) and run rows per TWS: speed, heel, trim."""
    j = int(np.argmin(np.abs(p.twa_deg - 90.0)))
    out = {}
    for name, d, conv in (("beat", p.beat, p.beat_converged), ("run", p.run, p.run_converged)):
        out[name] = {k: np.where(conv, np.asarray(d.get(k, np.full(p.tws_kn.size, np.nan)),
                                                  dtype=float), np.nan)
                     for k in ("speed_kn", "heel_deg", "flat", "reef", "crew")}
    out[f"reach {p.twa_deg[j]:g} deg"] = {
        k: np.where(p.converged[:, j], p.grid[k][:, j], np.nan) if k in p.grid else
        np.full(p.tws_kn.size, np.nan) for k in ("speed_kn", "heel_deg", "flat", "reef", "crew")}
    return out


def tws_png(p: Polar, path: str | Path, kind: str) -> Path:
    """Designer's charts against TWS: ``speed-vs-tws`` (boat speed at every grid TWA plus the
    beat and run), ``heel`` (heel of the beat, reach and run), ``trim`` (FLAT, REEF and crew
    position of the beat, reach and run)."""
    plt = _plt()
    rows = _points(p)
    tws = p.tws_kn
    if kind == "speed-vs-tws":
        fig, ax = plt.subplots(figsize=(8, 5.5))
        cmap = plt.get_cmap("plasma")
        for j, a in enumerate(p.twa_deg):
            ax.plot(tws, np.where(p.converged[:, j], p.speed_kn[:, j], np.nan), "o-", ms=3,
                    color=cmap(j / max(1, p.twa_deg.size - 1)), label=f"TWA {a:g}")
        ax.plot(tws, rows["beat"]["speed_kn"], "^--k", label="beat optimum")
        ax.plot(tws, rows["run"]["speed_kn"], "v--", color="grey", label="run optimum")
        ax.set_ylabel("boat speed (kn)")
        axes = [ax]
    elif kind == "heel":
        fig, ax = plt.subplots(figsize=(8, 5))
        for name, d in rows.items():
            ax.plot(tws, d["heel_deg"], "o-", label=name)
        ax.set_ylabel("heel (deg)")
        axes = [ax]
    elif kind == "trim":
        fig, axes = plt.subplots(3, 1, figsize=(8, 9), sharex=True)
        for ax, key, lab in zip(axes, ("flat", "reef", "crew"),
                                ("FLAT", "REEF (jib sets: RED/2)", "crew (1 = full to windward)"),
                                strict=True):
            for name, d in rows.items():
                ax.plot(tws, d[key], "o-", label=name)
            ax.set_ylabel(lab)
        axes = list(axes)
    else:
        raise ValueError(f"plot kind {kind!r}: use one of {PLOT_KINDS}")
    for ax in axes:
        ax.grid(True, alpha=0.3)
    axes[-1].set_xlabel("TWS (kn)")
    axes[0].legend(fontsize=8, ncol=2 if kind == "speed-vs-tws" else 1, loc="best")
    axes[0].set_title(f"{p.boat}: {kind}, mode {p.mode}, sea {p.meta.get('sea', 'orc')}")
    return _save(plt, fig, path)


def crossover_png(p: Polar, path: str | Path) -> Path:
    """Sail-crossover chart: the best sail set over the (TWA, TWS) grid."""
    plt = _plt()
    names = list(p.sail_sets) or sorted({s for r in p.sail for s in r if s})
    idx = {n: k for k, n in enumerate(names)}
    grid = np.full((p.tws_kn.size, p.twa_deg.size), np.nan)
    for i in range(p.tws_kn.size):
        for j in range(p.twa_deg.size):
            s = p.sail[i][j]
            if s is not None and p.converged[i, j]:
                grid[i, j] = idx.get(s, np.nan)
    fig, (ax, ax2) = plt.subplots(1, 2, figsize=(14, 5), gridspec_kw={"width_ratios": [3, 2]})
    cmap = plt.get_cmap("tab10", max(1, len(names)))
    ax.pcolormesh(np.arange(p.twa_deg.size + 1), np.arange(p.tws_kn.size + 1), grid,
                  cmap=cmap, vmin=-0.5, vmax=len(names) - 0.5, shading="flat")
    for i in range(p.tws_kn.size):
        for j in range(p.twa_deg.size):
            txt = p.sail[i][j] if p.converged[i, j] and p.sail[i][j] else "nc"
            ax.text(j + 0.5, i + 0.5, txt.replace("main+", ""), ha="center", va="center",
                    fontsize=7)
    ax.set_xticks(np.arange(p.twa_deg.size) + 0.5, [f"{a:g}" for a in p.twa_deg])
    ax.set_yticks(np.arange(p.tws_kn.size) + 0.5, [f"{t:g}" for t in p.tws_kn])
    ax.set_xlabel("TWA (deg)")
    ax.set_ylabel("TWS (kn)")
    ax.set_title(f"{p.boat}: best sail set per point")
    handles = [plt.Rectangle((0, 0), 1, 1, color=cmap(k)) for k in range(len(names))]
    ax2.legend(handles, names, loc="upper left", bbox_to_anchor=(1.01, 1.0), fontsize=8)
    # the same choice in apparent-wind coordinates (the usual crossover chart)
    awa = p.grid.get("awa_deg")
    aws = p.grid.get("aws_kn")
    if awa is not None and aws is not None:
        ok = np.isfinite(grid) & np.isfinite(awa) & np.isfinite(aws)
        ax2.scatter(np.abs(awa[ok]), aws[ok], c=[cmap(int(k)) for k in grid[ok]], s=40,
                    edgecolors="k", linewidths=0.3)
    ax2.set_xlabel("AWA (deg)")
    ax2.set_ylabel("AWS (kn)")
    ax2.set_title("best sail set vs apparent wind")
    ax2.grid(True, alpha=0.3)
    return _save(plt, fig, path)
