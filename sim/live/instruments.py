"""Instrument output of a live session: NMEA 0183 and AIS over UDP (``--nmea udp://HOST:PORT``).

The sentences are :mod:`logs.nmea_out`'s and :mod:`logs.ais`'s (plain records in, sentences
out); this module schedules and sends them. Rates (sim time; ``logs.nmea_out.RATES``):
HDT, HDG, XDR (heel, pitch), RSA at 10 Hz; VHW, MWV (R and T), MWD, VPW at 2 Hz; RMC, GGA,
VTG, ZDA at 1 Hz. Each group due at one instant goes out as one datagram (sentences CR LF
terminated). Other boats: AIS message 18 every ``ais_every_s`` (2 s; a real class B unit
reports every 30 s, too slow to race against) and message 24 A + B at first sight and every
``ais_static_every_s``. Start line: an ``XDR`` of generic transducers once a second
(``GUN`` time to gun s, ``LINE`` distance to the line m, ``BURN`` time to burn s, ``BIAS``
line bias deg) and a ``TXT`` when a flag changes (OCS, collision, overlap).
"""

from __future__ import annotations

import socket
from collections import Counter
from collections.abc import Mapping
from typing import Any

from yachtsim.logs import ais, nmea_out


class NmeaOutput:
    def __init__(self, host: str, port: int, *, ais_every_s: float = 2.0,
                 ais_static_every_s: float = 30.0, race_every_s: float = 1.0,
                 t0_s: float = 0.0) -> None:
        self.dest = (host, int(port))
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        if host.endswith(".255") or host == "<broadcast>":
            self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_BROADCAST, 1)
        self.sock.setblocking(False)
        self.schedule = nmea_out.Schedule(nmea_out.RATES, t0_s)
        self.ais_every_s = float(ais_every_s)
        self.ais_static_every_s = float(ais_static_every_s)
        self.race_every_s = float(race_every_s)
        self._next_ais = t0_s
        self._next_race = t0_s
        self._static_due: dict[int, float] = {}
        self._flags: dict[str, Any] = {}
        self.sent = Counter()
        self.datagrams = 0
        self.errors = 0
        self._due: list[str] = []

    def due(self, t_s: float) -> bool:
        """True when something is to be sent at ``t_s`` (call :meth:`send` then)."""
        self._due = self.schedule.due(t_s)
        ais_due = t_s + 1e-9 >= self._next_ais
        race_due = t_s + 1e-9 >= self._next_race
        return bool(self._due) or ais_due or race_due

    def _send(self, lines: list[str]) -> None:
        if not lines:
            return
        try:
            self.sock.sendto(("\r\n".join(lines) + "\r\n").encode("ascii"), self.dest)
            self.datagrams += 1
        except OSError:  # nobody listening (ICMP) or a full buffer: the next one will go
            self.errors += 1

    def send(self, t_s: float, rec: Mapping[str, Any], others: list[Mapping[str, Any]] = (),
             race: Mapping[str, Any] | None = None) -> None:
        """Send what :meth:`due` found due; ``rec`` is the own boat's plain record
        (``logs.nmea_out``), ``others`` AIS records (``logs.ais``), ``race`` the start numbers."""
        lines = nmea_out.sentences(rec, self._due) if self._due else []
        for s in self._due:
            self.sent[s] += 1
        self._due = []
        if t_s + 1e-9 >= self._next_ais:
            self._next_ais += max(self.ais_every_s, 1e-3) * (
                1 + int((t_s + 1e-9 - self._next_ais) // max(self.ais_every_s, 1e-3)))
            for o in others:
                lines += ais.position_report(o)
                self.sent["AIS18"] += 1
                m = int(o["mmsi"])
                if t_s + 1e-9 >= self._static_due.get(m, -1.0):
                    lines += ais.static_reports(o)
                    self.sent["AIS24"] += 2
                    self._static_due[m] = t_s + self.ais_static_every_s
        if race is not None and t_s + 1e-9 >= self._next_race:
            self._next_race += self.race_every_s * (
                1 + int((t_s + 1e-9 - self._next_race) // self.race_every_s))
            lines.append(nmea_out.xdr_generic([
                ("GUN", race.get("time_to_gun_s"), ""), ("LINE", race.get("to_line_m"), "M"),
                ("BURN", race.get("time_to_burn_s"), ""), ("BIAS", race.get("bias_deg"), "D")]))
            self.sent["XDR_START"] += 1
            for flag, text in (("ocs", "OCS: over the line at the gun"),
                               ("collision", "COLLISION with the other boat"),
                               ("overlap", "overlapped with the other boat")):
                v = bool(race.get(flag, False))
                if v != self._flags.get(flag, False):
                    lines.append(nmea_out.txt(text if v else f"clear: {text.split(':')[0]}"))
                    self.sent["TXT"] += 1
                self._flags[flag] = v
        self._send(lines)

    def close(self) -> None:
        self.sock.close()
