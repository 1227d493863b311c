"""The one file layer (yachtsim.files, forces.files): every bad input file is one line, every
output is written to a temporary name and renamed, no output replaces an input."""

from __future__ import annotations

import errno
import os
import sys
from pathlib import Path

import pytest
from yachtsim.forces.errors import UserError
from yachtsim.forces.files import (
    check_output_path,
    read_user_bytes,
    read_user_text,
    read_user_toml,
    write_atomic,
    write_text_atomic,
)

from yachtsim import files

POSIX = sys.platform != "win32"


def _one_line(exc: pytest.ExceptionInfo) -> str:
    text = str(exc.value)
    assert "\n" not in text
    return text


def test_regular_file_is_read(tmp_path: Path) -> None:
    p = tmp_path / "b.toml"
    p.write_text("\ufeffname = 'x'\n", encoding="utf-8")
    assert read_user_text(p, "boat file", ".toml") == "name = 'x'\n"  # BOM dropped
    assert read_user_toml(p, "boat file") == {"name": "x"}


def test_missing_folder_and_path_through_a_file(tmp_path: Path) -> None:
    with pytest.raises(UserError) as e:
        read_user_text(tmp_path / "nope.toml", "boat file", ".toml")
    assert _one_line(e) == f"{tmp_path / 'nope.toml'}: no such boat file"
    with pytest.raises(UserError) as e:
        read_user_text(tmp_path, "boat file", ".toml")
    assert _one_line(e) == f"{tmp_path}: is a folder; give a boat file (.toml)"
    (tmp_path / "f").write_text("x")
    with pytest.raises(UserError, match="a part of the path is a file"):
        read_user_text(tmp_path / "f" / "b.toml", "boat file", ".toml")


@pytest.mark.skipif(not POSIX, reason="FIFOs and devices are POSIX")
def test_fifo_and_devices_are_refused_without_reading(tmp_path: Path) -> None:
    fifo = tmp_path / "pipe.toml"
    os.mkfifo(fifo)  # reading it would block forever
    with pytest.raises(UserError) as e:
        read_user_text(fifo, "boat file", ".toml")
    assert _one_line(e) == f"{fifo}: is a FIFO (named pipe), not a file; give a boat file (.toml)"
    for dev in ("/dev/zero", "/dev/urandom"):  # reading them would never end
        if os.path.exists(dev):
            with pytest.raises(UserError, match="is a device, not a file"):
                read_user_bytes(dev, "offsets file")


@pytest.mark.skipif(not os.path.exists("/proc/self/mem"), reason="Linux /proc")
def test_unreadable_regular_file_is_one_line() -> None:
    with pytest.raises(UserError) as e:  # a regular file of size 0 whose read fails (EIO)
        read_user_text("/proc/self/mem", "boat file", ".toml")
    assert "/proc/self/mem: cannot read the boat file" in _one_line(e)


def test_size_caps(tmp_path: Path) -> None:
    assert files.cap_for("boat file") == 4 << 20
    assert files.cap_for("scenario file") == 4 << 20
    assert files.cap_for("NMEA log") == 16 << 30
    p = tmp_path / "big.toml"
    p.write_bytes(b"#" * 5000)
    with pytest.raises(UserError) as e:
        read_user_bytes(p, "boat file", ".toml", max_bytes=4096)
    assert _one_line(e) == f"{p}: 4.9 kB, larger than the 4 kB allowed for a boat file"


def test_text_that_is_not_text(tmp_path: Path) -> None:
    p = tmp_path / "b.toml"
    p.write_bytes(bytes(range(256)))
    with pytest.raises(UserError, match="not a text file; a boat file is UTF-8 TOML"):
        read_user_toml(p, "boat file")
    p.write_text("name = 'a\x00b'")
    with pytest.raises(UserError, match="NUL bytes"):
        read_user_toml(p, "boat file")


@pytest.mark.parametrize("text,fragment", [
    ("x = " + "[" * 3000 + "]" * 3000, "nested too deeply"),
    ("x = " + "{a = " * 2000 + "1" + "}" * 2000, "nested too deeply"),
    ("x = " + "9" * 5001, "a number with more than 4300 digits"),
    ("x = ", "not valid TOML: Invalid value"),
])
def test_toml_failures_are_one_line(tmp_path: Path, text: str, fragment: str) -> None:
    p = tmp_path / "s.toml"
    p.write_text(text)
    with pytest.raises(UserError) as e:
        read_user_toml(p, "scenario file")
    line = _one_line(e)
    assert line.startswith(f"{p}: not valid TOML") and fragment in line


def test_write_atomic_renames_and_leaves_no_temporary(tmp_path: Path) -> None:
    out = tmp_path / "o.json"
    write_text_atomic(out, "{}\n")
    assert out.read_bytes() == b"{}\n"
    assert sorted(x.name for x in tmp_path.iterdir()) == ["o.json"]
    umask = os.umask(0)
    os.umask(umask)
    assert out.stat().st_mode & 0o777 == 0o666 & ~umask  # the usual mode, not mkstemp's 0600


def test_write_atomic_failure_removes_the_temporary_and_keeps_the_old_file(tmp_path) -> None:
    out = tmp_path / "o.json"
    out.write_text("old")

    def full(tmp: Path) -> None:
        tmp.write_text("half")
        raise OSError(errno.ENOSPC, "No space left on device")

    with pytest.raises(UserError) as e:
        write_atomic(out, full)
    assert _one_line(e) == f"{out}: not written: no space left on the device of {tmp_path}"
    assert out.read_text() == "old"
    assert sorted(x.name for x in tmp_path.iterdir()) == ["o.json"]

    def boom(tmp: Path) -> None:
        tmp.write_text("half")
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        write_atomic(out, boom)
    assert sorted(x.name for x in tmp_path.iterdir()) == ["o.json"]


def test_write_verify_refuses_an_incomplete_result(tmp_path: Path) -> None:
    from yachtsim.logs.outputs import check_mcap, check_rrd

    for check in (check_mcap, check_rrd):
        with pytest.raises(UserError, match="was not completed"):
            write_atomic(tmp_path / "x.out", lambda tmp: tmp.write_bytes(b"junk"), verify=check)
    assert list(tmp_path.iterdir()) == []


def test_parent_is_a_file_and_missing_or_read_only_folders(tmp_path: Path, monkeypatch) -> None:
    (tmp_path / "afile").write_text("x")
    with pytest.raises(UserError) as e:
        write_text_atomic(tmp_path / "afile" / "o.txt", "x")
    assert _one_line(e) == f"{tmp_path / 'afile' / 'o.txt'}: not written: {tmp_path / 'afile'} " \
        "is a file, not a folder"
    with pytest.raises(UserError, match="the folder .* does not exist"):
        write_text_atomic(tmp_path / "no" / "o.txt", "x")
    with pytest.raises(UserError, match="afile is a file, not a folder"):
        check_output_path(tmp_path / "afile" / "o.txt", force=True)

    real_open = os.open

    def denied(path, flags, *a):  # root ignores chmod: simulate the read-only folder
        if str(path).endswith(".part"):
            raise PermissionError(errno.EACCES, "Permission denied")
        return real_open(path, flags, *a)

    monkeypatch.setattr(os, "open", denied)
    with pytest.raises(UserError) as e:
        write_text_atomic(tmp_path / "o.txt", "x")
    assert _one_line(e) == f"{tmp_path / 'o.txt'}: not written: no permission to write in the " \
        f"folder {tmp_path}"


def test_exclusive_names_never_replace(tmp_path: Path) -> None:
    a = write_text_atomic(tmp_path / "run.mcap", "1", exclusive=True)
    b = write_text_atomic(tmp_path / "run.mcap", "2", exclusive=True)
    c = write_text_atomic(tmp_path / "run.mcap", "3", exclusive=True)
    assert (a.name, b.name, c.name) == ("run.mcap", "run-1.mcap", "run-2.mcap")
    assert [p.read_text() for p in (a, b, c)] == ["1", "2", "3"]


def test_no_output_replaces_an_input_even_with_force(tmp_path: Path) -> None:
    src = tmp_path / "boat.toml"
    src.write_text("name = 'x'\n")
    link = tmp_path / "link.txt"
    os.link(src, link)
    with files.input_guard():
        read_user_toml(src, "boat file")
        for target in (src, link):
            with pytest.raises(UserError, match="is an input of this command"):
                check_output_path(target, force=True)
            with pytest.raises(UserError, match="is an input of this command"):
                write_text_atomic(target, "oops")
        if POSIX:
            sym = tmp_path / "sym.txt"
            sym.symlink_to(src)
            with pytest.raises(UserError, match="is an input of this command"):
                write_text_atomic(sym, "oops")
    assert src.read_text() == "name = 'x'\n"
    with pytest.raises(UserError, match="is an input of this command"):
        check_output_path(link, force=True, inputs=[src])  # explicit inputs, also by a link
    write_text_atomic(src, "name = 'y'\n")  # outside a command, a library may rewrite a file


def test_stale_parts_of_dead_processes(tmp_path: Path) -> None:
    mine = files.temp_name(tmp_path / "a.mcap")
    mine.write_text("x")
    dead = tmp_path / ".b.mcap.999999999.abcdef.part"
    dead.write_text("x")
    (tmp_path / ".c.rrd.999999999.abcdef.part").write_text("x")
    assert files.part_target(dead) == (tmp_path / "b.mcap", 999999999)
    digits = tmp_path / ".run.mcap.4242.123456.part"  # a random token of digits only
    assert files.part_target(digits) == (tmp_path / "run.mcap", 4242)
    assert files.part_target(tmp_path / ".run.mcap.4242.part") == (tmp_path / "run.mcap", 4242)
    assert files.stale_parts(tmp_path, ".mcap") == [dead]
    assert len(files.stale_parts(tmp_path)) == 2


def test_own_temporary_with_a_random_token_of_digits_is_not_stale(tmp_path: Path,
                                                                    monkeypatch) -> None:
    """The random token is six hex digits, all decimal about 6 % of the time ((10/16)^6): the
    first name parser then read the token as the PID of a dead writer, and the test above
    failed now and then. Forced here, so it is checked on every run, not by chance."""
    monkeypatch.setattr(files.secrets, "token_hex", lambda n: "123456"[: 2 * n])
    mine = files.temp_name(tmp_path / "a.mcap")
    mine.write_text("x")
    assert mine.name == f".a.mcap.{os.getpid()}.123456.part"
    assert files.part_target(mine) == (tmp_path / "a.mcap", os.getpid())
    assert files.stale_parts(tmp_path) == []


def test_writing_an_output_removes_its_own_stale_temporaries(tmp_path: Path) -> None:
    stale_json = tmp_path / ".p.json.999999999.abcdef.part"
    stale_mcap = tmp_path / ".r.mcap.999999999.abcdef.part"
    other = tmp_path / ".q.json.999999999.abcdef.part"
    for f in (stale_json, stale_mcap, other):
        f.write_text("half")
    write_text_atomic(tmp_path / "p.json", "{}")
    write_text_atomic(tmp_path / "r.mcap", "x")
    assert not stale_json.exists()  # useless: removed
    assert stale_mcap.exists() and other.exists()  # recoverable / another output's
