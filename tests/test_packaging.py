"""One import name: the repository's folders install as ``yachtsim.<folder>``.

Checks the package list in pyproject against the tree, that no module imports the bare
folder names (they would work in a checkout and fail in an installed wheel), and that the
package imports from a checkout and from a built wheel."""

from __future__ import annotations

import ast
import os
import subprocess
import sys
import tomllib
import zipfile
from pathlib import Path

import pytest

import yachtsim

ROOT = Path(__file__).resolve().parents[1]
BARE = set(yachtsim.SUBPACKAGES)


def _tree_packages() -> set[str]:
    found = {"yachtsim"}
    for base in ("yachtsim", *yachtsim.SUBPACKAGES):
        for init in (ROOT / base).rglob("__init__.py"):
            rel = init.parent.relative_to(ROOT).parts
            name = ".".join(rel) if rel[0] == "yachtsim" else "yachtsim." + ".".join(rel)
            found.add(name)
    return found


def test_pyproject_lists_every_package():
    cfg = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]
    assert set(cfg["packages"]) == _tree_packages()
    for name in yachtsim.SUBPACKAGES:
        assert cfg["package-dir"][f"yachtsim.{name}"] == name


def _python_files():
    for p in ROOT.rglob("*.py"):
        if not any(part.startswith(".") or part in ("build", "runs") for part in
                   p.relative_to(ROOT).parts):
            yield p


def test_no_module_imports_a_bare_folder_name():
    bad = []
    for p in _python_files():
        tree = ast.parse(p.read_text(encoding="utf-8"), str(p))
        for node in ast.walk(tree):
            names = []
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                names = [node.module]
            bad += [f"{p.relative_to(ROOT)}:{node.lineno} {n}" for n in names
                    if n.split(".")[0] in BARE]
    assert not bad, "bare imports (use yachtsim.<name>): " + ", ".join(bad)


def _run(code: str, cwd: Path, path: str) -> str:
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["PYTHONPATH"] = path
    out = subprocess.run([sys.executable, "-c", code], cwd=cwd, env=env, capture_output=True,
                         text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    return out.stdout.strip()


def test_checkout_import_finds_sibling_folders(tmp_path):
    code = ("import yachtsim.forces.wind as w, yachtsim.sim, yachtsim.scenarios as s;"
            "print(w.__file__); print(s.__file__)")
    wind, scen = _run(code, tmp_path, str(ROOT)).splitlines()
    assert Path(wind) == ROOT / "forces" / "wind.py"
    assert Path(scen) == ROOT / "scenarios" / "__init__.py"


@pytest.mark.slow
def test_wheel_holds_one_top_level_package_with_its_data(tmp_path):
    out = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w",
                          str(tmp_path), str(ROOT)], capture_output=True, text=True,
                         timeout=600)
    assert out.returncode == 0, out.stderr
    (whl,) = tmp_path.glob("yachtsim-*.whl")
    names = zipfile.ZipFile(whl).namelist()
    tops = {n.split("/")[0] for n in names if not n.split("/")[0].endswith(".dist-info")}
    assert tops == {"yachtsim"}
    for data in ("yachtsim/scenarios/tack.toml", "yachtsim/scenarios/boats/yd41.toml",
                 "yachtsim/forces/data/orc_rr_surfaces_fn_lvr_btr.csv",
                 "yachtsim/logs/imports/formats/tallinn.toml"):
        assert data in names
    site = tmp_path / "site"
    zipfile.ZipFile(whl).extractall(site)
    code = ("import yachtsim.forces.boat as b, yachtsim.scenarios as s, pathlib;"
            "p = pathlib.Path(s.__file__).parent / 'boats' / 'yd41.toml';"
            "print(b.__file__); print(b.load_boat(p).name)")
    where, _name = _run(code, tmp_path, str(site)).splitlines()
    assert Path(where).is_relative_to(site)


@pytest.mark.slow
def test_editable_install_maps_every_folder_to_the_checkout(tmp_path):
    """``pip install -e .`` (the README's development install) in a fresh venv: the package
    and the shipped data import from the checkout's folders, from outside the checkout."""
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True,
                   timeout=120)
    py = venv / ("Scripts/python.exe" if os.name == "nt" else "bin/python")
    # this interpreter's pip, installing into the new venv
    out = subprocess.run([sys.executable, "-m", "pip", "--python", str(py), "install", "-q",
                          "--no-deps", "-e", str(ROOT)], capture_output=True, text=True,
                         timeout=600)
    assert out.returncode == 0, out.stderr
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    code = ("import yachtsim, yachtsim.scenarios as s, yachtsim.cli, importlib.util as u;"
            "print(s.__file__); print(yachtsim.cli.__file__);"
            "print(*(u.find_spec('yachtsim.' + n).origin for n in yachtsim.SUBPACKAGES),"
            " sep='\\n')")
    res = subprocess.run([str(py), "-c", code], cwd=tmp_path, env=env, capture_output=True,
                         text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    got = [Path(x) for x in res.stdout.split()]
    assert got[0] == ROOT / "scenarios" / "__init__.py"
    assert got[1] == ROOT / "yachtsim" / "cli" / "__init__.py"
    assert got[2:] == [ROOT / n / "__init__.py" for n in yachtsim.SUBPACKAGES]
    assert (Path(got[0]).parent / "boats" / "yd41.toml").is_file()
