"""Files written by gncbench honour the umask."""

from __future__ import annotations

import os
import stat
import subprocess
import sys
import textwrap

import pytest

from gncbench._io import FILE_MODE, UMASK, atomic_path, atomic_write, write_json


def _mode(path) -> int:
    return stat.S_IMODE(os.stat(path).st_mode)


def test_umask_is_read_without_changing_it():
    old = os.umask(0o022)
    os.umask(old)
    assert old == UMASK
    assert FILE_MODE == 0o666 & ~UMASK


def test_atomic_writers_give_the_umask_mode(tmp_path):
    atomic_write(tmp_path / "a.txt", "x")
    write_json(tmp_path / "b.json", {"a": 1})
    with atomic_path(tmp_path / "c.bin") as tmp:
        tmp.write_bytes(b"y")
    for name in ("a.txt", "b.json", "c.bin"):
        assert _mode(tmp_path / name) == FILE_MODE, name
    assert FILE_MODE != 0o600 or UMASK == 0o177


@pytest.mark.parametrize("umask", [0o022, 0o027, 0o002])
@pytest.mark.slow
def test_files_follow_the_umask_of_the_process(tmp_path, subprocess_env, umask):
    script = textwrap.dedent(f"""
        import os, sys
        os.umask({umask:#o})
        from gncbench._io import atomic_write, write_json
        atomic_write(sys.argv[1] + "/a.txt", "x")
        write_json(sys.argv[1] + "/b.json", [1])
    """)
    subprocess.run([sys.executable, "-c", script, str(tmp_path)], check=True,
                   env=subprocess_env)
    for name in ("a.txt", "b.json"):
        assert _mode(tmp_path / name) == 0o666 & ~umask, name


def test_exported_mat_is_not_private(tmp_path):
    from gncbench.flutter.controllers.export_linear import save_mat
    from gncbench.flutter.evaluation.registry import build_controller

    save_mat(build_controller("lqg").controller, tmp_path / "k.mat")
    assert _mode(tmp_path / "k.mat") == FILE_MODE
