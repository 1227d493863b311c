"""A prescribed rudder schedule read from a log: one of our MCAP run logs, or a CSV with the
columns ``t_s`` and ``rudder_deg`` (a scenario's ``[prescribed] log = FILE``)."""

from __future__ import annotations

from yachtsim.forces.errors import UserError
from yachtsim.sim.scenario import Scenario

__all__ = ["rudder_table_from_log"]


def rudder_table_from_log(path: str, scn: Scenario) -> list[list[float]]:
    """[[t_s, rudder_deg], ...] from a prescribed-rudder log: one of our MCAP run logs, or a
    CSV with the columns t_s and rudder_deg. Every problem is one line naming the file."""
    import math
    from pathlib import Path

    from yachtsim.forces.files import check_user_input, read_user_text
    from yachtsim.logs.errors import LogFormatError

    p = Path(path)
    if not p.is_absolute():
        p = scn.path.parent / p
    where = f"{scn.path}: prescribed.log = {path!r}"
    try:
        check_user_input(p, "prescribed rudder log", ".mcap or .csv")
    except UserError as exc:
        raise UserError(f"{where}: {exc}") from None
    if p.suffix.lower() == ".mcap":
        from yachtsim.logs.mcap_reader import read_track

        try:
            tracks = read_track(p)
        except LogFormatError as exc:
            raise UserError(f"{where}: {exc}") from None
        tr = next(iter(tracks.values()))
        key = "controls.rudder_deg" if "controls.rudder_deg" in tr else "rudder_deg"
        tkey = "controls.t_s" if key.startswith("controls.") and "controls.t_s" in tr else "t_s"
        if key not in tr or tkey not in tr:
            raise UserError(f"{where}: no rudder_deg channel")
        rows = [[float(a), float(b)] for a, b in zip(tr[tkey], tr[key], strict=False)]
    else:
        import csv

        text = read_user_text(p, "prescribed rudder log", ".mcap or .csv",
                              max_bytes=64 << 20)  # an hour at 100 Hz is about 10 MB
        table = list(csv.DictReader(text.splitlines()))
        if not table or "t_s" not in table[0] or "rudder_deg" not in table[0]:
            raise UserError(f"{where}: a CSV needs the columns t_s and rudder_deg")
        rows = []
        for i, r in enumerate(table):
            try:
                rows.append([float(r["t_s"]), float(r["rudder_deg"])])
            except (TypeError, ValueError):
                raise UserError(f"{where}: line {i + 2}: t_s and rudder_deg must be numbers, "
                                f"got {r.get('t_s')!r}, {r.get('rudder_deg')!r}") from None
    if not rows:
        raise UserError(f"{where}: no rudder samples")
    for i, (t, a) in enumerate(rows):
        if not (math.isfinite(t) and math.isfinite(a)) or abs(a) > 90.0:
            raise UserError(f"{where}: sample {i + 1} (t_s = {t!r}, rudder_deg = {a!r}): "
                            "times and angles must be finite numbers, angles within "
                            "-90..90 deg")
    ts = [r[0] for r in rows]
    if any(b <= a for a, b in zip(ts, ts[1:], strict=False)):
        raise UserError(f"{where}: the times (t_s) must increase")
    return rows
