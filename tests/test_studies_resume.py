"""Resume after a real ``kill -9``; a changed study file is refused; Dask equals local."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pandas as pd
import pytest
from typer.testing import CliRunner

import sbhm
from sbhm.studies.commands import app
from sbhm.studies.runner import run_study
from sbhm.studies.spec import read_study_file
from sbhm.studies.store import open_store

SRC = str(Path(sbhm.__file__).resolve().parents[1])

# 60 runs of the paper's 0.5 s Euler window in 30 chunks: long enough to be killed
LONG = """\
[study]
name = "kill-me"
solver = "euler"
duration = 0.5
[model]
name = "sbhm"
[occupants]
presets = ["5F", "50M", "95M"]
[excitation]
kind = "upthrow"
peak_velocity = [5.0, 6.5, 8.0, 10.0]
[parameters]
"elements.seat_base.law.damping" = [1000.0, 1500.0, 2000.0, 3000.0, 4000.0]
"""


def _env() -> dict[str, str]:
    env = dict(os.environ)
    env["PYTHONPATH"] = SRC + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    return env


def test_resume_after_kill_9_runs_exactly_the_missing_chunks(tmp_path: Path) -> None:
    study_file = tmp_path / "study.toml"
    study_file.write_text(LONG)
    out = tmp_path / "killed"
    proc = subprocess.Popen(
        [sys.executable, "-m", "sbhm.studies.commands", "run", str(study_file), "--out", str(out), "--chunk", "2", "--quiet"],
        env=_env(), stdout=subprocess.PIPE, stderr=subprocess.PIPE,
    )
    chunks = out / "chunks"
    deadline = time.monotonic() + 300
    while time.monotonic() < deadline and proc.poll() is None:
        if chunks.is_dir() and len(list(chunks.glob("chunk-*.parquet"))) >= 3:
            break
        time.sleep(0.01)
    if proc.poll() is not None:
        pytest.fail(f"the study ended before it could be killed: {proc.communicate()}")
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait(timeout=60)
    assert proc.returncode == -signal.SIGKILL
    assert not (out / "results.parquet").exists()

    store = open_store(out)
    finished = store.finished()
    assert 3 <= len(finished) < store.chunks == 30
    before = {}
    for c in finished:  # every finished chunk is whole: readable, with exactly its runs
        frame = pd.read_parquet(store.chunk_path(c))
        assert list(frame["run"]) == list(range(2 * c, 2 * c + 2))
        st = store.chunk_path(c).stat()
        before[c] = (st.st_ino, st.st_mtime_ns, store.chunk_path(c).read_bytes())

    reported: list[int] = []
    run_study(read_study_file(study_file), out, progress=lambda done, total: reported.append(done))
    assert reported[0] == 2 * len(finished)  # resumed from exactly the finished runs
    assert reported[-1] == 60 and len(reported) == 1 + 30 - len(finished)  # one report per missing chunk
    for c, (ino, mtime, data) in before.items():  # finished chunks were not run again
        st = store.chunk_path(c).stat()
        assert (st.st_ino, st.st_mtime_ns) == (ino, mtime) and store.chunk_path(c).read_bytes() == data
    resumed = sbhm.load_study(out)
    assert list(resumed["run"]) == list(range(60))

    whole = run_study(read_study_file(study_file), tmp_path / "whole", chunk=2)
    assert (out / "results.parquet").read_bytes() == (whole.root / "results.parquet").read_bytes()

    # the study file changes: the folder is refused, nothing is touched
    study_file.write_text(LONG.replace("1000.0, 1500.0", "1000.0, 1600.0"))
    result = CliRunner().invoke(app, ["run", str(study_file), "--out", str(out), "--quiet"])
    assert result.exit_code == 2
    assert "the study file changed" in result.stderr and result.stderr.startswith("error: ")
    assert (out / "results.parquet").read_bytes() == (whole.root / "results.parquet").read_bytes()


def test_a_status_of_a_killed_study_and_partial_results(tmp_path: Path) -> None:
    study_file = tmp_path / "study.toml"
    study_file.write_text(LONG.replace("duration = 0.5", "duration = 0.02"))
    study = read_study_file(study_file)
    out = tmp_path / "part"
    run_study(study, out, chunk=4)
    (out / "results.parquet").unlink()
    open_store(out).chunk_path(2).unlink()
    (out / "chunks" / ".chunk-000003.parquet.abc.tmp").write_bytes(b"half a chunk")  # killed while writing
    status = CliRunner().invoke(app, ["status", str(out)])
    assert "56 of 60 runs done (14 of 15 chunks)" in status.stdout and "not finished" in status.stdout
    with pytest.raises(sbhm.InputError, match="not finished"):
        sbhm.load_study(out)
    assert len(sbhm.load_study(out, partial=True)) == 56
    run_study(study, out)
    assert not list((out / "chunks").glob(".*.tmp"))
    assert list(sbhm.load_study(out)["run"]) == list(range(60))


def test_an_existing_folder_that_is_no_study_is_refused(tmp_path: Path) -> None:
    study_file = tmp_path / "study.toml"
    study_file.write_text(LONG)
    (tmp_path / "busy").mkdir()
    (tmp_path / "busy" / "notes.txt").write_text("mine")
    result = CliRunner().invoke(app, ["run", str(study_file), "--out", str(tmp_path / "busy")])
    assert result.exit_code == 2 and "is not a study folder" in result.stderr
    assert sorted(p.name for p in (tmp_path / "busy").iterdir()) == ["notes.txt"]


def test_dask_local_cluster_with_two_workers_is_bit_identical_to_local(tmp_path: Path) -> None:
    pytest.importorskip("distributed")
    study_file = tmp_path / "study.toml"
    study_file.write_text(LONG.replace("duration = 0.5", "duration = 0.05").replace(', "95M"', "")
                          .replace(", 6.5, 8.0", "").replace(", 1500.0, 2000.0, 3000.0", ""))
    study = read_study_file(study_file)
    local = run_study(study, tmp_path / "local", chunk=2)
    dask = run_study(study, tmp_path / "dask", scheduler="dask", workers=2, chunk=2, timeout=120)
    assert local.runs == 8
    assert (dask.root / "results.parquet").read_bytes() == (local.root / "results.parquet").read_bytes()
