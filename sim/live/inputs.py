"""Inputs of a live session: the UDP control port and the terminal keyboard.

Both are polled by the session loop between steps and never block: the control socket is
non-blocking, the keyboard is read with ``select`` and a zero timeout.

Control port (``--control udp://HOST:PORT``): one JSON object or NMEA 0183 sentences per
datagram (:func:`sim.live.commands.parse_datagram`). An invalid datagram is counted
(``invalid``, with the last reason in ``last_error``) and answered with nothing.

Keyboard: the terminal is put in cbreak mode (keys arrive one by one without echo; Ctrl-C
still interrupts) and restored on close, also after an exception. Arrow keys arrive as
``ESC [ A..D`` or, in application-cursor mode (tmux, some ssh clients), ``ESC O A..D``;
both are read. Without a terminal (stdin not a TTY: a pipe, a service, CI) there is no
keyboard and :attr:`Keyboard.available` is False.

=========  ===================================================================
key        action
=========  ===================================================================
<- / ->    2 deg to port / starboard: the rudder at the helm, the target with
           the autopilot
up / down  luff up / bear away 2 deg (engages the autopilot on the TWA)
space      rudder amidships (takes the helm)
t / g      tack / gybe (the manoeuvre programmes)
b / l      bear away / luff up 20 deg
h          head to wind
a          autopilot on (present TWA) / off (holds the rudder)
s          sheets: release / trim
q          quit
=========  ===================================================================
"""

from __future__ import annotations

import os
import socket
from typing import Any
from urllib.parse import urlsplit

from yachtsim.sim.live.commands import Command, CommandError, parse_datagram


def parse_udp_url(text: str, default_port: int | None = None, what: str = "--control"
                  ) -> tuple[str, int]:
    """``udp://HOST:PORT`` (or ``HOST:PORT``, ``:PORT``) -> (host, port); ValueError with one
    line naming the option otherwise."""
    s = text.strip()
    if "://" not in s:
        s = "udp://" + s
    u = urlsplit(s)
    if u.scheme != "udp":
        raise ValueError(f"{what} = {text}: must be udp://HOST:PORT")
    try:
        port = u.port
    except ValueError:
        raise ValueError(f"{what} = {text}: the port must be 1..65535") from None
    port = port if port is not None else default_port
    if port is None or not 0 < port < 65536:
        raise ValueError(f"{what} = {text}: give a port, udp://HOST:PORT")
    return (u.hostname or "127.0.0.1"), int(port)


class UdpControl:
    """The control port: a bound, non-blocking UDP socket."""

    MAX_PER_POLL = 64

    def __init__(self, host: str, port: int, variation_deg: float = 0.0,
                 max_rudder_deg: float = 35.0) -> None:
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.setblocking(False)
        self.sock.bind((host, port))
        self.address = self.sock.getsockname()
        self.variation_deg = variation_deg
        self.max_rudder_deg = max_rudder_deg
        self.received = 0
        self.invalid = 0
        self.last_error = ""
        self.first_rx_wall: float | None = None

    def poll(self) -> list[Command]:
        out: list[Command] = []
        for _ in range(self.MAX_PER_POLL):
            try:
                data, _addr = self.sock.recvfrom(65535)
            except (BlockingIOError, InterruptedError):
                break
            except OSError:  # e.g. a stray ICMP error; the port stays open
                break
            self.received += 1
            try:
                out.extend(parse_datagram(data, self.variation_deg, self.max_rudder_deg))
            except CommandError as exc:
                self.invalid += 1
                self.last_error = str(exc)
            except Exception as exc:  # never let a datagram stop the loop
                self.invalid += 1
                self.last_error = f"{exc.__class__.__name__}"
        return out

    def close(self) -> None:
        self.sock.close()


_ARROWS = {"A": "up", "B": "down", "C": "right", "D": "left"}


def keys_to_commands(keys: list[str], nudge_deg: float = 2.0) -> list[Command]:
    """Key names (``left``, ``right``, ``up``, ``down``, single characters) -> commands."""
    out: list[Command] = []
    for k in keys:
        c = None
        if k == "left":
            c = Command("nudge", -nudge_deg, source="keyboard")
        elif k == "right":
            c = Command("nudge", nudge_deg, source="keyboard")
        elif k in ("up", "down"):
            c = Command("twa_step", nudge_deg if k == "down" else -nudge_deg, source="keyboard")
        elif k == " ":
            c = Command("centre", source="keyboard")
        elif k in ("t", "T"):
            c = Command("manoeuvre", params={"name": "tack"}, source="keyboard")
        elif k in ("g", "G"):
            c = Command("manoeuvre", params={"name": "gybe"}, source="keyboard")
        elif k in ("b", "B"):
            c = Command("manoeuvre", params={"name": "bear_away"}, source="keyboard")
        elif k in ("l", "L"):
            c = Command("manoeuvre", params={"name": "luff_up"}, source="keyboard")
        elif k in ("h", "H"):
            c = Command("manoeuvre", params={"name": "head_to_wind"}, source="keyboard")
        elif k in ("a", "A"):
            c = Command("toggle_autopilot", source="keyboard")
        elif k in ("s", "S"):
            c = Command("sheet_toggle", source="keyboard")
        elif k in ("q", "Q"):
            c = Command("quit", source="keyboard")
        if c is not None:
            out.append(c)
    return out


def decode_keys(buf: str) -> tuple[list[str], str]:
    """Split terminal input into key names; returns (keys, unfinished escape sequence)."""
    keys: list[str] = []
    i = 0
    while i < len(buf):
        ch = buf[i]
        if ch == "\x1b":
            if i + 1 >= len(buf):
                return keys, buf[i:]
            if buf[i + 1] in "[O":
                if i + 2 >= len(buf):
                    return keys, buf[i:]
                j = i + 2
                while j < len(buf) and buf[j] in "0123456789;":  # ESC [ 1 ; 5 C etc.
                    j += 1
                if j >= len(buf):
                    return keys, buf[i:]
                name = _ARROWS.get(buf[j])
                if name:
                    keys.append(name)
                i = j + 1
                continue
            i += 1  # a lone ESC
            continue
        keys.append(ch)
        i += 1
    return keys, ""


class Keyboard:
    """Non-blocking key reader on a terminal file descriptor (default: stdin)."""

    def __init__(self, fd: int | None = None, enable: bool = True) -> None:
        self.fd = 0 if fd is None else fd
        self.available = False
        self._saved: Any = None
        self._pending = ""
        self.keys_read = 0
        if not enable:
            return
        try:
            import termios
            import tty
        except ImportError:  # not a POSIX terminal
            return
        try:
            if not os.isatty(self.fd):
                return
            self._saved = termios.tcgetattr(self.fd)
            tty.setcbreak(self.fd, termios.TCSANOW)
        except (OSError, termios.error):
            self._saved = None
            return
        self.available = True

    def poll(self) -> list[str]:
        """Key names typed since the last poll (never blocks)."""
        if not self.available:
            return []
        import select

        data = b""
        try:
            while select.select([self.fd], [], [], 0)[0]:
                chunk = os.read(self.fd, 256)
                if not chunk:  # the terminal went away (hang-up)
                    self.available = False
                    break
                data += chunk
                if len(data) > 4096:
                    break
        except OSError:
            self.available = False
        if not data and not self._pending:
            return []
        keys, self._pending = decode_keys(self._pending + data.decode("utf-8", "replace"))
        self.keys_read += len(keys)
        return keys

    def close(self) -> None:
        if self._saved is not None:
            import termios

            try:
                termios.tcsetattr(self.fd, termios.TCSADRAIN, self._saved)
            except (OSError, termios.error):
                pass
            self._saved = None
        self.available = False
