"""Special and foreign files, checks before work, a full disk (issue 16, items 4-9 and 11).

FIFOs (``os.mkfifo``) and device nodes made with ``os.mknod`` inside ``tmp_path`` stand in for
special files; nothing here touches a real system file. Readers that would block on a FIFO
run in a subprocess with a timeout, so that a regression fails instead of hanging.
"""

from __future__ import annotations

import os
import stat
import subprocess
import sys
from importlib import resources
from pathlib import Path

import pytest

from gncbench import InputError
from gncbench._io import (
    atomic_path,
    atomic_write,
    check_output_target,
    created_dir,
    read_input_file,
)

EXAMPLE_FCL = resources.files("gncbench") / "data" / "fuzzy_example.fcl"


def _one_line_2(status: int, err: str) -> None:
    assert status == 2, err
    assert len(err.strip().splitlines()) == 1 and err.startswith("gncbench: error: "), err
    assert "Traceback" not in err


def _cli(args: list[str], env: dict[str, str], cwd: Path, timeout: float = 120):
    """``python -m gncbench ARGS`` in a subprocess (a hang fails by the timeout)."""
    proc = subprocess.run([sys.executable, "-m", "gncbench", *args], env=env, cwd=cwd,
                          capture_output=True, text=True, timeout=timeout)
    return proc.returncode, proc.stdout, proc.stderr


def _special(tmp_path: Path, kind: str, name: str = "target") -> Path:
    """A FIFO, a character device (the null device's numbers, inside tmp_path), or a link."""
    p = tmp_path / name
    if kind == "fifo":
        os.mkfifo(p)
    elif kind == "chardev":
        try:
            os.mknod(p, stat.S_IFCHR | 0o666, os.makedev(1, 3))
        except (PermissionError, OSError) as exc:
            pytest.skip(f"cannot create a device node here: {exc}")
    else:
        (tmp_path / "real.bin").write_bytes(b"real")
        p.symlink_to(tmp_path / "real.bin")
    return p


def _unchanged(p: Path, kind: str) -> None:
    st = os.lstat(p)
    expected = {"fifo": stat.S_ISFIFO, "chardev": stat.S_ISCHR, "symlink": stat.S_ISLNK}[kind]
    assert expected(st.st_mode), f"{p} is no longer a {kind}"
    if kind == "symlink":
        assert (p.parent / "real.bin").read_bytes() == b"real"


# -- the shared checks -------------------------------------------------------------------------


@pytest.mark.parametrize("kind", ["fifo", "chardev", "symlink"])
def test_atomic_writers_never_replace_a_special_file_or_a_link(tmp_path, kind):
    p = _special(tmp_path, kind)
    with pytest.raises(InputError, match="gncbench replaces only regular files"):
        atomic_write(p, "x")
    with pytest.raises(InputError), atomic_path(p) as _tmp:
        pass
    _unchanged(p, kind)
    assert sorted(q.name for q in tmp_path.iterdir() if q.name.startswith(".")) == []


@pytest.mark.parametrize("kind", ["fifo", "chardev", "symlink"])
def test_check_output_target_refuses_special_files_and_links(tmp_path, kind):
    p = _special(tmp_path, kind)
    with pytest.raises(InputError, match="--x"):
        check_output_target(p, "--x", "file")
    with pytest.raises(InputError, match="--x"):
        check_output_target(p, "--x", "dir")


def test_check_output_target_refuses_a_linked_folder(tmp_path):
    (tmp_path / "real").mkdir()
    (tmp_path / "link").symlink_to(tmp_path / "real")
    with pytest.raises(InputError, match="symbolic link"):
        check_output_target(tmp_path / "link", "--out", "dir")
    # links above the target are followed
    assert check_output_target(tmp_path / "link" / "sub", "--out", "dir")


# -- item 4-6: output options ------------------------------------------------------------------


@pytest.mark.parametrize("kind", ["fifo", "chardev", "symlink"])
def test_robustness_out_on_a_special_file_is_refused_before_work(tmp_path, run_cli, kind,
                                                               monkeypatch):
    def no_study(*_a, **_k):
        raise AssertionError("the study ran before --out was checked")

    monkeypatch.setattr("gncbench.flutter.studies.robustness.prepare_study", no_study)
    p = _special(tmp_path, kind)
    status, out, err = run_cli("flutter", "robustness", "--samples", "3", "--scheduler",
                               "serial", "--controllers", "open-loop", "--out", str(p))
    _one_line_2(status, err)
    assert "--out" in err and out == ""
    _unchanged(p, kind)


@pytest.mark.parametrize("kind", ["fifo", "chardev", "symlink"])
def test_export_mat_on_a_special_file_is_refused(tmp_path, run_cli, kind, monkeypatch):
    def no_design(*_a, **_k):
        raise AssertionError("the controller was designed before --export-mat was checked")

    monkeypatch.setattr("gncbench.flutter.evaluation.registry.build_controller", no_design)
    p = _special(tmp_path, kind)
    status, _, err = run_cli("flutter", "evaluate", "--controller", "lqg", "--export-mat",
                             str(p))
    _one_line_2(status, err)
    assert "--export-mat" in err
    _unchanged(p, kind)


@pytest.mark.slow  # a subprocess: ~10 s under load
@pytest.mark.parametrize("kind", ["fifo", "symlink"])
def test_results_on_a_special_file_is_refused_without_hanging(tmp_path, subprocess_env, kind):
    p = _special(tmp_path, kind)
    status, _, err = _cli(["flutter", "robustness", "--samples", "3", "--scheduler", "serial",
                           "--controllers", "open-loop", "--results", str(p)],
                          subprocess_env, tmp_path, timeout=120)
    _one_line_2(status, err)
    assert "--results" in err
    _unchanged(p, kind)


@pytest.mark.parametrize("kind", ["fifo", "symlink"])
def test_tether_out_files_and_folder_on_special_files_are_refused(tmp_path, run_cli, kind):
    folder = tmp_path / "sol"
    folder.mkdir()
    p = _special(folder, kind, "trajectory.csv")
    status, _, err = run_cli("tether", "solve", "--l0", "1", "--lf", "2", "--out", str(folder))
    _one_line_2(status, err)
    assert "trajectory.csv" in err
    _unchanged(p, kind)
    (tmp_path / "mapdir").mkdir()
    (tmp_path / "maplink").symlink_to(tmp_path / "mapdir")
    status, _, err = run_cli("tether", "map", "--n", "1", "--out", str(tmp_path / "maplink"))
    _one_line_2(status, err)
    assert "symbolic link" in err
    assert list((tmp_path / "mapdir").iterdir()) == []


def test_reproduce_out_as_a_link_is_refused(tmp_path, run_cli):
    (tmp_path / "real").mkdir()
    (tmp_path / "R").symlink_to(tmp_path / "real")
    status, _, err = run_cli("reproduce", "--quick", "--out", str(tmp_path / "R"))
    _one_line_2(status, err)
    assert list((tmp_path / "real").iterdir()) == []


# -- item 9: build-aero and the cache are checked before the build ------------------------------


@pytest.mark.parametrize("target", ["folder", "", "missing-parent", "fifo"])
def test_build_aero_out_is_checked_before_the_build(tmp_path, run_cli, monkeypatch, target):
    def no_build(*_a, **_k):
        raise AssertionError("the table was built before --out was checked")

    monkeypatch.setattr("gncbench.flutter.model.aero_tables.build_table", no_build)
    value = {"folder": str(tmp_path), "": "", "missing-parent": str(tmp_path / "no" / "t.npz"),
             "fifo": str(_special(tmp_path, "fifo", "t.npz") if target == "fifo" else "")}[target]
    before = sorted(p.name for p in tmp_path.iterdir())
    status, _, err = run_cli("flutter", "build-aero", "--coarse", "--no-progress", "--out",
                             value)
    _one_line_2(status, err)
    assert f"--out = {value!r}" in err  # the target, not a temporary name
    assert sorted(p.name for p in tmp_path.iterdir()) == before
    leftovers = [p for p in tmp_path.parent.iterdir() if p.name.startswith(f".{tmp_path.name}.")]
    assert leftovers == []  # no temporary file beside a folder given as --out


def test_cache_dir_that_is_a_file_is_found_before_the_build(tmp_path, monkeypatch):
    from gncbench.flutter.model import aero_tables, dlm

    def no_build(*_a, **_k):
        raise AssertionError("the table was built before the cache folder was checked")

    cache = tmp_path / "cache"
    cache.write_text("a file, not a folder")
    monkeypatch.setenv("GNCBENCH_CACHE_DIR", str(cache))
    monkeypatch.setattr(aero_tables, "build_table", no_build)
    other = dlm.PlanformGeometry(0.3, 0.7, 0.4, 0.7, 0.3, 0.6)  # not a shipped geometry
    aero_tables.table_for.cache_clear()
    try:
        with pytest.raises(InputError, match="GNCBENCH_CACHE_DIR"):
            aero_tables.table_for(other, dlm.Mesh(4, 4), progress=False)
    finally:
        aero_tables.table_for.cache_clear()
    assert cache.read_text() == "a file, not a folder"


# -- item 7: input files -----------------------------------------------------------------------


_VALID = {"--wing": b"", "FCL": EXAMPLE_FCL.read_bytes(), "--csv": b"e,de\n0,0\n"}


def _inputs(tmp_path: Path, option: str) -> dict[str, Path]:
    big = tmp_path / "big.txt"
    with open(big, "wb") as fh:  # valid, then blank lines beyond every stated limit (16 MiB)
        fh.write(_VALID[option] + b"\n" * ((16 << 20) + 1))
    rnd = tmp_path / "random.bin"
    rnd.write_bytes(bytes((i * 193 + 7) % 256 for i in range(300)))  # 300 bytes, not UTF-8
    latin = tmp_path / "latin1.txt"
    latin.write_bytes("e,de\n0,0 # caf\xe9\n".encode("latin-1"))
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    return {"big": big, "random": rnd, "latin": latin, "fifo": fifo}


@pytest.mark.slow  # a subprocess each (a FIFO would hang the old readers): ~2-13 s each
@pytest.mark.parametrize("which", ["big", "random", "latin", "fifo", "zero"])
@pytest.mark.parametrize("option", ["--wing", "FCL", "--csv"])
def test_input_files_are_refused_with_one_line(tmp_path, subprocess_env, which, option):
    files = _inputs(tmp_path, option)
    if which == "zero":  # a device like /dev/zero, made inside tmp_path
        p = tmp_path / "zero"
        try:
            os.mknod(p, stat.S_IFCHR | 0o666, os.makedev(1, 5))
        except (PermissionError, OSError) as exc:
            pytest.skip(f"cannot create a device node here: {exc}")
    else:
        p = files[which]
    csv = tmp_path / "in.csv"
    csv.write_text("e,de\n0,0\n")
    args = {"--wing": ["flutter", "boundary", "--mach", "0.5", "--wing", str(p)],
            "FCL": ["fuzzy", "eval", str(p), "--csv", str(csv)],
            "--csv": ["fuzzy", "eval", str(EXAMPLE_FCL), "--csv", str(p)]}[option]
    status, out, err = _cli(args, subprocess_env, tmp_path, timeout=120)
    _one_line_2(status, err)
    assert str(p) in err and out == ""


def test_read_input_file_limits_and_content(tmp_path):
    p = tmp_path / "a.txt"
    p.write_bytes(b"\xef\xbb\xbfhello")
    assert read_input_file(p, "--x", 100) == "hello"
    with pytest.raises(InputError, match="at most 4 bytes"):
        read_input_file(p, "--x", 4)
    p.write_bytes(b"he\x00llo")
    with pytest.raises(InputError, match="NUL byte at offset 2"):
        read_input_file(p, "--x", 100)
    (tmp_path / "link").symlink_to(p)  # reading through a link is harmless: allowed
    p.write_text("x")
    assert read_input_file(tmp_path / "link", "--x", 100) == "x"
    with pytest.raises(InputError, match="a folder"):
        read_input_file(tmp_path, "--x", 100)


# -- item 8: the rule count --------------------------------------------------------------------


def _fcl_with_rules(n: int) -> str:
    text = EXAMPLE_FCL.read_text(encoding="utf-8")
    head, rest = text.split("    RULE 1 :", 1)
    tail = rest[rest.index("END_RULEBLOCK"):]
    rules = "".join(f"    RULE {i + 1} : IF e IS Z AND de IS Z THEN gain IS HIGH;\n"
                    for i in range(n))
    return head + rules + tail


@pytest.mark.slow
def test_an_fcl_beyond_the_rule_limit_is_refused_with_one_line(tmp_path, run_cli):
    from gncbench.fuzzy import MAX_RULES, parse_fcl

    assert len(parse_fcl(_fcl_with_rules(MAX_RULES)).rules) == MAX_RULES
    f = tmp_path / "many.fcl"
    f.write_text(_fcl_with_rules(MAX_RULES + 1))
    csv = tmp_path / "in.csv"
    csv.write_text("e,de\n0,0\n")
    status, out, err = run_cli("fuzzy", "eval", str(f), "--csv", str(csv))
    _one_line_2(status, err)
    assert f"more than {MAX_RULES} rules" in err and f"{f}:" in err and out == ""


def test_a_system_beyond_the_rule_limit_is_refused():
    from gncbench.fuzzy import MAX_RULES, FuzzySystem, parse_fcl

    fis = parse_fcl(_fcl_with_rules(2))
    with pytest.raises(InputError, match=f"at most {MAX_RULES} rules"):
        FuzzySystem(fis.inputs, fis.outputs, fis.rules * (MAX_RULES // 2 + 1))


# -- item 11: a full disk ----------------------------------------------------------------------


@pytest.fixture
def full_disk(tmp_path):
    """A private 64 KiB tmpfs mounted inside tmp_path (skipped where mounting is refused)."""
    d = tmp_path / "tiny"
    d.mkdir()
    proc = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=64k", "tmpfs", str(d)],
                          capture_output=True, text=True)
    if proc.returncode != 0:
        pytest.skip(f"cannot mount a private tmpfs: {proc.stderr.strip()}")
    try:
        yield d
    finally:
        subprocess.run(["umount", str(d)], check=False)


def test_a_full_disk_names_the_file_and_leaves_no_temporary_file(full_disk):
    target = full_disk / "big.bin"
    with pytest.raises(OSError) as exc:
        atomic_write(target, b"x" * (256 << 10))
    assert exc.value.filename == str(target)
    assert list(full_disk.iterdir()) == []


def test_created_dir_removes_what_it_created_on_failure(tmp_path):
    with pytest.raises(RuntimeError), created_dir(tmp_path / "a" / "b") as d:
        assert d.is_dir()
        raise RuntimeError
    assert list(tmp_path.iterdir()) == []
    (tmp_path / "keep").mkdir()
    with pytest.raises(RuntimeError), created_dir(tmp_path / "keep") as d:
        raise RuntimeError
    assert (tmp_path / "keep").is_dir()


@pytest.mark.slow
def test_tether_solve_on_a_full_disk(full_disk, run_cli):
    out = full_disk / "sol"
    status, _, err = run_cli("tether", "solve", "--l0", "1", "--lf", "10", "--out", str(out))
    _one_line_2(status, err)
    assert "No space left on device" in err
    assert f"{out}{os.sep}" in err  # the file is named
    assert ".tmp" not in err
    assert not out.exists()  # no empty folder
    assert list(full_disk.iterdir()) == []
