"""The other boat of a live session: a second ``yachtsim live`` over UDP, or a recorded track.

Peer exchange (``--peer udp://HOST:PORT``, listening on ``--peer-listen PORT``, default the
same port): each side sends one JSON datagram per logged sample (10 Hz by default)::

    {"yachtsim": "peer/1", "id": "<random session id>", "role": "master" | "follower",
     "seq": n, "t_s": sim time, "boat": {name, mmsi, loa_m, beam_m, lat_deg, lon_deg,
     heading_deg, cog_deg, sog_kn, speed_kn, heel_deg, twa_deg, rudder_deg},
     "session": {...}}                                   # master only, once a second

The master is master of time, wind and start: its ``session`` record carries the wind section
and seed of its scenario, the start line and gun, the geographic origin and the UTC epoch of
sim time 0. The follower waits for it before it starts (bounded), takes that wind, line, origin
and epoch, starts at the master's sim time, and from then on corrects its pacing when the two
sim times drift apart by more than two steps. Datagrams from another session id (a stale
process), of another protocol or malformed are counted and dropped. A peer silent for
:data:`PEER_TIMEOUT_S` is reported lost (its AIS target is no longer sent).

Recorded opponent (``--opponent LOG``): any log ``yachtsim replay`` imports (NMEA, CSV, GPX,
our MCAP), sailed back on the session's clock: sample ``t`` of the session shows the log at
``t + offset_s``; positions, headings (unwrapped) and speeds interpolated linearly.
"""

from __future__ import annotations

import json
import math
import os
import socket
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

PROTOCOL = "peer/1"
PEER_TIMEOUT_S = 3.0
SESSION_EVERY_S = 1.0


@dataclass
class OtherBoat:
    """The latest known state of the other boat (edge units)."""

    name: str
    mmsi: int
    loa_m: float
    beam_m: float
    lat_deg: float
    lon_deg: float
    heading_deg: float
    cog_deg: float
    sog_kn: float
    speed_kn: float
    heel_deg: float
    twa_deg: float
    rudder_deg: float = 0.0
    t_s: float = 0.0

    @classmethod
    def from_dict(cls, d: dict[str, Any], t_s: float) -> OtherBoat:
        def num(k: str, default: float = math.nan) -> float:
            v = d.get(k, default)
            if isinstance(v, bool) or not isinstance(v, int | float):
                raise ValueError(f"boat.{k}: not a number")
            return float(v)

        lat, lon = num("lat_deg"), num("lon_deg")
        if not (-90 <= lat <= 90 and -180 <= lon <= 360):
            raise ValueError("boat position out of range")
        mmsi = d.get("mmsi")
        if isinstance(mmsi, bool) or not isinstance(mmsi, int):
            raise ValueError("boat.mmsi: not an integer")
        return cls(name=str(d.get("name", "peer"))[:40], mmsi=mmsi, loa_m=num("loa_m", 12.0),
                   beam_m=num("beam_m", 3.8), lat_deg=lat, lon_deg=lon,
                   heading_deg=num("heading_deg"), cog_deg=num("cog_deg"),
                   sog_kn=num("sog_kn"), speed_kn=num("speed_kn", 0.0),
                   heel_deg=num("heel_deg", 0.0), twa_deg=num("twa_deg", 0.0),
                   rudder_deg=num("rudder_deg", 0.0), t_s=t_s)


class PeerLink:
    """One UDP socket: sends our state to the peer, receives theirs (non-blocking)."""

    def __init__(self, peer: tuple[str, int], listen: tuple[str, int], role: str = "master"
                 ) -> None:
        if role not in ("master", "follower"):
            raise ValueError(f"peer role {role!r}: master or follower")
        self.peer = peer
        self.role = role
        self.id = os.urandom(6).hex()
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.setblocking(False)
        self.sock.bind(listen)
        self.address = self.sock.getsockname()
        self.seq = 0
        self.sent = 0
        self.received = 0
        self.invalid = 0
        self.send_errors = 0
        self.other: OtherBoat | None = None
        self.other_id: str | None = None
        self.last_rx_s: float | None = None  # own sim time of the last good datagram
        self.master_t_s: float | None = None  # master's sim time in that datagram
        self.session: dict[str, Any] | None = None  # the master's session record
        self._last_session_s = -math.inf

    def send(self, t_s: float, boat: dict[str, Any], session: dict[str, Any] | None = None
             ) -> None:
        msg: dict[str, Any] = {"yachtsim": PROTOCOL, "id": self.id, "role": self.role,
                               "seq": self.seq, "t_s": t_s, "boat": boat}
        if self.role == "master" and session is not None and \
                t_s - self._last_session_s >= SESSION_EVERY_S - 1e-9:
            msg["session"] = session
            self._last_session_s = t_s
        self.seq += 1
        try:
            self.sock.sendto(json.dumps(msg, allow_nan=False, separators=(",", ":")).encode(),
                             self.peer)
            self.sent += 1
        except (OSError, ValueError):  # nobody listening yet, or a NaN in the state
            self.send_errors += 1

    def poll(self, own_t_s: float) -> int:
        """Read what arrived; returns the number of good datagrams."""
        good = 0
        for _ in range(64):
            try:
                data, _addr = self.sock.recvfrom(65535)
            except (BlockingIOError, InterruptedError):
                break
            except OSError:
                break
            self.received += 1
            try:
                self._take(json.loads(data), own_t_s)
                good += 1
            except (ValueError, TypeError, KeyError, AttributeError, RecursionError):
                self.invalid += 1
        return good

    def _take(self, msg: Any, own_t_s: float) -> None:
        if not isinstance(msg, dict) or msg.get("yachtsim") != PROTOCOL:
            raise ValueError("not a peer datagram")
        pid = msg.get("id")
        if not isinstance(pid, str) or pid == self.id:
            raise ValueError("bad id")
        if self.other_id is not None and pid != self.other_id:
            if self.last_rx_s is not None and own_t_s - self.last_rx_s < PEER_TIMEOUT_S:
                raise ValueError("a second peer while the first is alive")
        t = msg.get("t_s")
        if isinstance(t, bool) or not isinstance(t, int | float) or not math.isfinite(t):
            raise ValueError("t_s")
        boat = OtherBoat.from_dict(msg["boat"], float(t))
        role = msg.get("role")
        if role == "master" and self.role == "master":
            raise ValueError("both sides are master: start one with --follow")
        self.other = boat
        self.other_id = pid
        self.last_rx_s = own_t_s
        if role == "master":
            self.master_t_s = float(t)
            if isinstance(msg.get("session"), dict):
                self.session = msg["session"]

    def alive(self, own_t_s: float) -> bool:
        return self.last_rx_s is not None and own_t_s - self.last_rx_s < PEER_TIMEOUT_S

    def close(self) -> None:
        self.sock.close()


class RecordedOpponent:
    """A recorded track sailed back as the opponent (see the module docstring)."""

    def __init__(self, t_s: np.ndarray, lat_deg: np.ndarray, lon_deg: np.ndarray,
                 heading_rad: np.ndarray, sog_ms: np.ndarray, cog_rad: np.ndarray,
                 heel_rad: np.ndarray | None = None, twa_rad: np.ndarray | None = None,
                 name: str = "opponent", mmsi: int = 123456799, loa_m: float = 12.0,
                 beam_m: float = 3.8, offset_s: float = 0.0) -> None:
        self.t = np.asarray(t_s, float)
        ok = np.isfinite(self.t) & np.isfinite(lat_deg) & np.isfinite(lon_deg)
        if ok.sum() < 2:
            raise ValueError("the opponent log has fewer than two positions")
        self.t = self.t[ok]
        self.lat = np.asarray(lat_deg, float)[ok]
        self.lon = np.asarray(lon_deg, float)[ok]

        def ang(a: np.ndarray | None, fallback: np.ndarray | None) -> np.ndarray:
            a = np.asarray(a if a is not None else np.full(ok.size, np.nan), float)[ok]
            if fallback is not None:
                fb = np.asarray(fallback, float)[ok]
                a = np.where(np.isfinite(a), a, fb)
            fin = np.isfinite(a)
            if not fin.any():
                return np.zeros(self.t.size)
            a = np.interp(self.t, self.t[fin], a[fin])
            return np.unwrap(a)

        self.cog = ang(cog_rad, None)
        self.hdg = ang(heading_rad, self.cog)
        sog = np.asarray(sog_ms, float)[ok]
        fin = np.isfinite(sog)
        self.sog = np.interp(self.t, self.t[fin], sog[fin]) if fin.any() else np.zeros(self.t.size)
        self.heel = ang(heel_rad, None) if heel_rad is not None else np.zeros(self.t.size)
        self.twa = ang(twa_rad, None) if twa_rad is not None else np.zeros(self.t.size)
        self.name, self.mmsi, self.loa_m, self.beam_m = name, mmsi, loa_m, beam_m
        self.offset_s = float(offset_s)

    @property
    def span_s(self) -> tuple[float, float]:
        return float(self.t[0] - self.offset_s), float(self.t[-1] - self.offset_s)

    def at(self, t_s: float) -> OtherBoat | None:
        """The opponent at session time ``t_s`` (None outside the log)."""
        tt = t_s + self.offset_s
        if not self.t[0] <= tt <= self.t[-1]:
            return None

        def i(a: np.ndarray) -> float:
            return float(np.interp(tt, self.t, a))

        def wrap(x: float) -> float:
            return (math.degrees(x) + 180.0) % 360.0 - 180.0

        return OtherBoat(name=self.name, mmsi=self.mmsi, loa_m=self.loa_m, beam_m=self.beam_m,
                         lat_deg=i(self.lat), lon_deg=i(self.lon),
                         heading_deg=math.degrees(i(self.hdg)) % 360.0,
                         cog_deg=math.degrees(i(self.cog)) % 360.0, sog_kn=i(self.sog) / 0.514444,
                         speed_kn=i(self.sog) / 0.514444, heel_deg=math.degrees(i(self.heel)),
                         twa_deg=wrap(i(self.twa)), t_s=t_s)


def opponent_from_log(path: str, offset_s: float = 0.0, mapping: str | None = None,
                      name: str | None = None, mmsi: int = 123456799) -> RecordedOpponent:
    """Import ``path`` (``logs.imports.import_log``) as a :class:`RecordedOpponent`.
    Raises ``logs.imports.ImportSetupError`` / ValueError with a one-line message."""
    from yachtsim.logs.imports import import_log

    track, _rep = import_log(path, mapping=mapping)
    if offset_s < 0 or offset_s > track.t_s[-1]:
        raise ValueError(f"--opponent-at = {offset_s:g}: outside the log (0 to "
                         f"{track.t_s[-1]:.0f} s)")
    return RecordedOpponent(track.t_s, track.lat_deg, track.lon_deg, track.hdg_rad,
                            track.sog_mps, track.cog_rad, track.heel_rad, track.twa_rad,
                            name=name or f"opponent {Path(path).stem}"[:20], mmsi=mmsi,
                            offset_s=offset_s)
