"""Atomic outputs: complete files or none, the permissions of any new file
(the umask applies), and the process umask never touched to get there."""

from __future__ import annotations

import os
import stat
import subprocess
import sys
import threading

import pytest

from fixturegen import atomic
from fixturegen.atomic import atomic_path, write_bytes, write_text


def test_the_umask_is_never_read_or_set(tmp_path, monkeypatch):
    def forbidden(*_):
        raise AssertionError("os.umask called: it changes the mask of every thread")

    monkeypatch.setattr(os, "umask", forbidden)
    write_text(tmp_path / "a.json", "{}")
    write_bytes(tmp_path / "sub" / "b.pdf", b"%PDF")
    assert (tmp_path / "a.json").read_text() == "{}"
    assert (tmp_path / "sub" / "b.pdf").read_bytes() == b"%PDF"


@pytest.mark.skipif(os.name != "posix", reason="POSIX permissions")
@pytest.mark.parametrize("mask", [0o022, 0o027, 0o077, 0o002])
def test_outputs_get_the_mode_of_any_new_file(tmp_path, mask):
    code = ("import os, sys; from fixturegen.atomic import write_text; "
            f"os.umask({mask}); write_text(sys.argv[1], 'x'); open(sys.argv[2], 'w').close()")
    ours, plain = tmp_path / "ours.txt", tmp_path / "plain.txt"
    subprocess.run([sys.executable, "-c", code, str(ours), str(plain)], check=True, timeout=60)
    mode = stat.S_IMODE(ours.stat().st_mode)
    assert mode == 0o666 & ~mask == stat.S_IMODE(plain.stat().st_mode), oct(mode)


def test_a_failed_write_leaves_the_old_file_and_no_temporary(tmp_path):
    target = tmp_path / "r.json"
    write_text(target, "old")
    with pytest.raises(RuntimeError), atomic_path(target) as tmp:
        tmp.write_text("half")
        raise RuntimeError("crash mid-way")
    assert target.read_text() == "old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["r.json"]


def test_parallel_writers_in_threads_never_collide(tmp_path):
    names = [f"p{i}.json" for i in range(40)]

    def write(name: str) -> None:
        for k in range(5):
            write_text(tmp_path / name, f"{name}:{k}")

    threads = [threading.Thread(target=write, args=(n,)) for n in names]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert sorted(p.name for p in tmp_path.iterdir()) == sorted(names)
    assert all((tmp_path / n).read_text() == f"{n}:4" for n in names)


def test_temporary_names_are_retried_when_taken(tmp_path, monkeypatch):
    tokens = iter(["aaaaaaaa", "aaaaaaaa", "bbbbbbbb"])
    monkeypatch.setattr(atomic.secrets, "token_hex", lambda _n: next(tokens))
    first = atomic._new_temp(tmp_path, "x.json")
    second = atomic._new_temp(tmp_path, "x.json")
    assert first.name == ".x.json.aaaaaaaa.tmp" and second.name == ".x.json.bbbbbbbb.tmp"
