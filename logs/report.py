"""The coach's race report: one self-contained HTML file, its pictures embedded as PNG.

Plain records in (the leg and manoeuvre dicts of ``yachtsim replay --json``, arrays of the
estimated track), text out: `race_report_html` returns the HTML, the caller writes it
(atomically). Nothing needs a network to open it: the CSS is inline and the pictures are
``data:image/png;base64`` URIs. Identical inputs give identical bytes: the figures are drawn
with matplotlib's Agg canvas (no pyplot state), fonts are matplotlib's own DejaVu, and the PNG
metadata that would carry a version or a date is dropped (``metadata={"Software": None}``).

The same column definitions (`LEG_COLUMNS`, `MANOEUVRE_COLUMNS`, `OPPONENT_COLUMNS`) make the
HTML tables and the text tables of the terminal output (`text_table`).

Pictures: the track map (legs coloured by kind, manoeuvres numbered), the wind-shift plot
(the slow true wind direction over time, coloured by board, with each leg's mean and the
lifts/headers shaded), the polar-% plot (boat speed and VMG as % of the polar's targets,
per sample smoothed over a minute) and, with an opponent, the distance apart and the lead
along the wind.
"""

from __future__ import annotations

import base64
import html
import io
import math
from collections.abc import Callable, Mapping, Sequence
from datetime import UTC, datetime
from typing import Any

import numpy as np

Column = tuple[str, str, Callable[[Any], str]]


def _num(fmt: str) -> Callable[[Any], str]:
    def f(v: Any) -> str:
        if v is None or (isinstance(v, float) and not math.isfinite(v)):
            return "-"
        try:
            return format(float(v), fmt)
        except (TypeError, ValueError):
            return str(v)
    return f


def _mmss(v: Any) -> str:
    if v is None or not math.isfinite(float(v)):
        return "-"
    s = int(round(float(v)))
    return f"{s // 3600:d}:{s // 60 % 60:02d}:{s % 60:02d}" if s >= 3600 else \
        f"{s // 60:d}:{s % 60:02d}"


def _txt(v: Any) -> str:
    if isinstance(v, list | tuple):
        return "+".join(str(x) for x in v) if v else "-"
    return "-" if v is None else str(v)


LEG_COLUMNS: tuple[Column, ...] = (
    ("kind", "leg", _txt), ("t_start_s", "from", _mmss), ("duration_s", "time", _mmss),
    ("distance_m", "dist m", _num(".0f")), ("tws_kn", "TWS kn", _num(".1f")),
    ("twd_deg", "TWD", _num(".0f")), ("twa_deg", "|TWA|", _num(".0f")),
    ("speed_kn", "speed kn", _num(".2f")), ("vmg_kn", "VMG kn", _num(".2f")),
    ("speed_pct", "speed %", _num(".0f")), ("vmg_pct", "VMG %", _num(".0f")),
    ("tacks", "tacks", _num(".0f")), ("gybes", "gybes", _num(".0f")),
    ("lifted_s", "lifted", _mmss), ("headed_s", "headed", _mmss),
)
MANOEUVRE_COLUMNS: tuple[Column, ...] = (
    ("n", "#", _num(".0f")), ("kind", "kind", _txt), ("t_s", "time", _mmss),
    ("tws_kn", "TWS kn", _num(".1f")), ("twa_before_deg", "TWA in", _num(".0f")),
    ("twa_after_deg", "TWA out", _num(".0f")), ("heading_change_deg", "turn deg", _num(".0f")),
    ("duration_s", "dur s", _num(".0f")), ("entry_speed_kn", "entry kn", _num(".2f")),
    ("min_speed_kn", "min kn", _num(".2f")), ("time_to_recover_s", "recover s", _num(".0f")),
    ("distance_lost_m", "lost m", _num(".1f")),
    ("distance_lost_boat_lengths", "lost BL", _num(".2f")), ("includes", "via", _txt),
)
OPPONENT_COLUMNS: tuple[Column, ...] = (
    ("leg", "leg", _txt), ("t_start_s", "from", _mmss), ("duration_s", "time", _mmss),
    ("lead_start_m", "lead at start m", _num("+.0f")), ("lead_end_m", "lead at end m",
                                                        _num("+.0f")),
    ("gained_m", "gained m", _num("+.0f")), ("distance_apart_m", "apart at end m",
                                             _num(".0f")),
)


def text_table(rows: Sequence[Mapping[str, Any]], columns: Sequence[Column]) -> str:
    """Fixed-width text table of ``rows`` (one line per row, a header line first)."""
    cells = [[h for _, h, _ in columns]] + [[f(r.get(k)) for k, _, f in columns] for r in rows]
    w = [max(len(c[i]) for c in cells) for i in range(len(columns))]
    lines = ["  ".join(c[i].rjust(w[i]) if i else c[i].ljust(w[i])
                       for i in range(len(columns))) for c in cells]
    return "\n".join(lines)


def _html_table(rows: Sequence[Mapping[str, Any]], columns: Sequence[Column],
                cls: str) -> str:
    head = "".join(f"<th>{html.escape(h)}</th>" for _, h, _ in columns)
    body = "".join(
        "<tr>" + "".join(f"<td>{html.escape(f(r.get(k)))}</td>" for k, _, f in columns)
        + "</tr>" for r in rows)
    return f'<table class="{cls}"><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>'


# --------------------------------------------------------------------------- pictures
_COLOURS = {"upwind": "#1f77b4", "reach": "#2ca02c", "downwind": "#ff7f0e",
            "motoring": "#7f7f7f", "prestart": "#9467bd", "postfinish": "#8c564b"}


def _png(fig: Any) -> str:
    from matplotlib.backends.backend_agg import FigureCanvasAgg

    FigureCanvasAgg(fig)
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90, metadata={"Software": None})
    return base64.b64encode(buf.getvalue()).decode("ascii")


def _figure(w: float = 9.0, h: float = 4.0) -> Any:
    from matplotlib.figure import Figure

    return Figure(figsize=(w, h), layout="constrained")


def _leg_index(t: np.ndarray, legs: Sequence[Mapping[str, Any]]) -> list[tuple[str, np.ndarray]]:
    out = []
    for lg in legs:
        m = (t >= lg["t_start_s"]) & (t <= lg["t_end_s"])
        out.append((str(lg["kind"]), m))
    return out


def track_map_png(series: Mapping[str, np.ndarray], legs, manoeuvres,
                  opponent: Mapping[str, np.ndarray] | None = None) -> str:
    t, n, e = series["t_s"], series["north_m"], series["east_m"]
    fig = _figure(7.0, 7.0)
    ax = fig.add_subplot()
    ax.plot(e, n, color="#cccccc", lw=1.0, zorder=1)
    seen = set()
    for kind, m in _leg_index(t, legs):
        ax.plot(np.where(m, e, np.nan), np.where(m, n, np.nan), color=_COLOURS.get(kind, "k"),
                lw=2.0, label=kind if kind not in seen else None, zorder=2)
        seen.add(kind)
    if opponent is not None:
        ax.plot(opponent["east_m"], opponent["north_m"], color="#d62728", lw=1.0, ls="--",
                label="opponent", zorder=1)
    for i, mv in enumerate(manoeuvres, 1):
        k = int(np.clip(np.searchsorted(t, mv["t_s"]), 0, t.size - 1))
        ax.plot(e[k], n[k], "o", ms=5, color="k", zorder=3)
        ax.annotate(str(i), (e[k], n[k]), textcoords="offset points", xytext=(4, 4),
                    fontsize=8)
    ax.plot(e[:1], n[:1], "^", ms=8, color="g", label="log start", zorder=3)
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_xlabel("east, m")
    ax.set_ylabel("north, m")
    ax.set_title("Track (numbers: manoeuvres in the table)")
    ax.grid(True, alpha=0.3)
    if seen or opponent is not None:
        ax.legend(loc="best", fontsize=8)
    return _png(fig)


def wind_shift_png(series: Mapping[str, np.ndarray], legs) -> str:
    t = series["t_s"] / 60.0
    twd = series["twd_slow_deg"]
    twa = series["twa_deg"]
    fig = _figure()
    ax = fig.add_subplot()
    if np.isfinite(twd).any():
        ref = math.degrees(math.atan2(np.nanmean(np.sin(np.radians(twd))),
                                      np.nanmean(np.cos(np.radians(twd)))))
        y = ref + ((twd - ref + 180.0) % 360.0 - 180.0)  # continuous about the mean
        stb = twa > 0
        ax.plot(t, np.where(stb, y, np.nan), ".", ms=2, color="#2ca02c", label="starboard")
        ax.plot(t, np.where(~stb, y, np.nan), ".", ms=2, color="#d62728", label="port")
        for lg in legs:
            if lg["kind"] not in ("upwind", "reach", "downwind") or lg.get("twd_deg") is None:
                continue
            m = ref + ((float(lg["twd_deg"]) - ref + 180.0) % 360.0 - 180.0)
            a, b = lg["t_start_s"] / 60.0, lg["t_end_s"] / 60.0
            ax.hlines(m, a, b, colors="k", lw=1.0)
            sel = (t >= a) & (t <= b)
            side = np.sign(twa[sel])
            lift = side * (y[sel] - m)
            ax.fill_between(t[sel], m, y[sel], where=lift > 2.0, color="#2ca02c", alpha=0.15,
                            lw=0)
            ax.fill_between(t[sel], m, y[sel], where=lift < -2.0, color="#d62728", alpha=0.15,
                            lw=0)
        ax.legend(loc="best", fontsize=8)
    else:
        ax.text(0.5, 0.5, "no wind in the log", ha="center", transform=ax.transAxes)
    from matplotlib.ticker import FuncFormatter

    ax.yaxis.set_major_formatter(FuncFormatter(lambda y, _pos: f"{y % 360:.0f}"))
    ax.set_xlabel("minutes from the log start")
    ax.set_ylabel("TWD, deg (from)")
    ax.set_title("Wind shifts: slow TWD by board; each leg's mean (line), lifted (green) and "
                 "headed (red) shaded")
    ax.grid(True, alpha=0.3)
    return _png(fig)


def polar_pct_png(series: Mapping[str, np.ndarray], legs) -> str:
    t = series["t_s"] / 60.0
    fig = _figure()
    ax = fig.add_subplot()
    sp, vp = series.get("speed_pct"), series.get("vmg_pct")
    if sp is not None and np.isfinite(sp).any():
        ax.plot(t, sp, lw=1.0, color="#1f77b4", label="boat speed % of target")
        if vp is not None and np.isfinite(vp).any():
            ax.plot(t, vp, lw=1.0, color="#ff7f0e", label="VMG % of target")
        ax.axhline(100.0, color="k", lw=0.8)
        for lg in legs:
            ax.axvspan(lg["t_start_s"] / 60.0, lg["t_end_s"] / 60.0,
                       color=_COLOURS.get(lg["kind"], "w"), alpha=0.06, lw=0)
        ax.set_ylim(0, 140)
        ax.legend(loc="best", fontsize=8)
    else:
        ax.text(0.5, 0.5, "no polar given (--polar FILE) or no wind: no targets",
                ha="center", transform=ax.transAxes)
    ax.set_xlabel("minutes from the log start")
    ax.set_ylabel("% of polar target")
    ax.set_title("Performance against the polar (1 min mean)")
    ax.grid(True, alpha=0.3)
    return _png(fig)


def opponent_png(series: Mapping[str, np.ndarray]) -> str:
    t = series["t_s"] / 60.0
    fig = _figure()
    ax = fig.add_subplot()
    ax.plot(t, series["lead_m"], color="#1f77b4", label="lead along the wind, m (+ = ahead)")
    ax.plot(t, series["distance_apart_m"], color="#7f7f7f", lw=0.8, label="distance apart, m")
    ax.axhline(0.0, color="k", lw=0.8)
    ax.set_xlabel("minutes from the log start")
    ax.set_ylabel("m")
    ax.set_title("Boat against boat")
    ax.legend(loc="best", fontsize=8)
    ax.grid(True, alpha=0.3)
    return _png(fig)


_CSS = """body{font-family:sans-serif;margin:1.5em;color:#222}
h1{font-size:1.4em}h2{font-size:1.15em;margin-top:1.6em}
table{border-collapse:collapse;font-size:0.85em;margin:0.5em 0}
th,td{border:1px solid #ccc;padding:2px 6px;text-align:right}
th{background:#f0f0f0}td:first-child,th:first-child{text-align:left}
img{max-width:100%;height:auto;border:1px solid #eee}
.note{color:#555;font-size:0.9em}dl{display:grid;grid-template-columns:max-content auto;
gap:2px 12px}dt{font-weight:bold}"""


def _iso(epoch_s: float) -> str:
    return datetime.fromtimestamp(float(epoch_s), tz=UTC).strftime("%Y-%m-%d %H:%M:%S UTC")


def race_report_html(summary: Mapping[str, Any], legs: Sequence[Mapping[str, Any]],
                     manoeuvres: Sequence[Mapping[str, Any]],
                     series: Mapping[str, np.ndarray],
                     opponent: Mapping[str, Any] | None = None,
                     branch_text: str | None = None) -> str:
    """The report (see the module text).

    ``summary``: ``title``, ``log``, ``epoch_s``, ``duration_s`` and free ``facts`` (a mapping
    of label -> text) and ``notes`` (list of text). ``series`` arrays on one time base:
    ``t_s``, ``north_m``, ``east_m``, ``twd_slow_deg``, ``twa_deg`` and optionally
    ``speed_pct``, ``vmg_pct``. ``opponent``: ``table`` (rows of `OPPONENT_COLUMNS`),
    ``series`` (``t_s``, ``lead_m``, ``distance_apart_m``) and ``track`` (north/east arrays).
    """
    mans = [dict(m, n=i) for i, m in enumerate(manoeuvres, 1)]
    title = html.escape(str(summary.get("title", "Race report")))
    parts = [f"<!DOCTYPE html><html lang=\"en\"><head><meta charset=\"utf-8\">"
             f"<title>{title}</title><style>{_CSS}</style></head><body>",
             f"<h1>{title}</h1>"]
    facts = {"log": summary.get("log", ""),
             "start": _iso(summary["epoch_s"]) if "epoch_s" in summary else "",
             "duration": _mmss(summary.get("duration_s", math.nan))}
    facts.update({str(k): str(v) for k, v in (summary.get("facts") or {}).items()})
    parts.append("<dl>" + "".join(f"<dt>{html.escape(k)}</dt><dd>{html.escape(str(v))}</dd>"
                                  for k, v in facts.items()) + "</dl>")
    for n in summary.get("notes") or []:
        parts.append(f'<p class="note">{html.escape(str(n))}</p>')
    parts.append("<h2>Legs</h2>")
    parts.append(_html_table(legs, LEG_COLUMNS, "legs") if legs else
                 '<p class="note">no legs (no wind in the log?)</p>')
    parts.append("<h2>Manoeuvres</h2>")
    parts.append(_html_table(mans, MANOEUVRE_COLUMNS, "manoeuvres") if mans else
                 '<p class="note">no manoeuvres</p>')
    opp_track = opponent.get("track") if opponent else None
    pics = [("Track", track_map_png(series, legs, manoeuvres, opp_track)),
            ("Wind shifts", wind_shift_png(series, legs)),
            ("Polar %", polar_pct_png(series, legs))]
    if opponent:
        parts.append("<h2>Boat against boat</h2>")
        parts.append(_html_table(opponent.get("table", []), OPPONENT_COLUMNS, "opponent"))
        pics.append(("Boat against boat", opponent_png(opponent["series"])))
    if branch_text:
        parts.append("<h2>What if</h2><pre>" + html.escape(branch_text) + "</pre>")
    for name, b64 in pics:
        parts.append(f"<h2>{html.escape(name)}</h2><img alt=\"{html.escape(name)}\" "
                     f"src=\"data:image/png;base64,{b64}\">")
    parts.append("</body></html>\n")
    return "\n".join(parts)
