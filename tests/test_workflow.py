"""The Snakemake workflow: job graph, config validation, and (opt-in) a full run
of config/test.yaml killed with SIGKILL and resumed."""

import os
import re
import shutil
import signal
import subprocess
import time

import h5py
import pytest

from gallop.config import REPO_ROOT


def snakemake(*args, cwd=REPO_ROOT, timeout=600):
    return subprocess.run(["snakemake", *args], cwd=cwd, capture_output=True, text=True,
                          timeout=timeout)


def _job_count(output, rule):
    match = re.search(rf"^{rule}\s+(\d+)$", output, re.M)
    return int(match.group(1)) if match else 0


def test_default_config_expands_to_496_solves(tmp_path):
    proc = snakemake("-n", "--cores", "2", "--directory", str(tmp_path), "-s",
                     str(REPO_ROOT / "Snakefile"), "--configfile", str(REPO_ROOT / "config.yaml"))
    assert proc.returncode == 0, proc.stderr
    assert _job_count(proc.stdout, "solve") == 8 * 62


def test_continuation_chains(tmp_path):
    proc = snakemake("results/solutions/RG2/v2.20.h5", "-n", "--cores", "2", "--directory",
                     str(tmp_path), "-s", str(REPO_ROOT / "Snakefile"),
                     "--configfile", str(REPO_ROOT / "config.yaml"))
    assert proc.returncode == 0, proc.stderr
    # 2.20 needs 2.10, which needs the cold seed 2.00: three solves
    assert _job_count(proc.stdout, "solve") == 3


@pytest.mark.parametrize("override, message", [
    ("grid: {intervals_single: 4, intervals_other: 2, colour: red}", "colour"),
    ("speeds: {start: 0.5, stop: 6.6, step: 0, seed: 2.0, search_min: 0.1, search_max: 8.0}", "step"),
    ("gaits: [TG0, XG9]", "XG9"),
])
def test_bad_config_is_rejected(tmp_path, override, message):
    bad = tmp_path / "bad.yaml"
    bad.write_text(override + "\n")
    proc = snakemake("-n", "--cores", "1", "--directory", str(tmp_path), "-s",
                     str(REPO_ROOT / "Snakefile"), "--configfile", str(REPO_ROOT / "config.yaml"),
                     str(bad))
    assert proc.returncode != 0
    assert message in proc.stdout + proc.stderr


def _copy_repo(dst):
    for name in ("Snakefile", "config.yaml", "config", "workflow"):
        src = REPO_ROOT / name
        (shutil.copytree if src.is_dir() else shutil.copy)(src, dst / name)


def test_solves_depend_only_on_their_sections(tmp_path):
    """Editing the simulation or the sweep's range leaves the solves' config alone."""
    _copy_repo(tmp_path)
    base = ("--cores", "1", "--configfile", "config/test.yaml")
    assert snakemake("results/config.yaml", *base, cwd=tmp_path).returncode == 0
    other = tmp_path / "other.yaml"
    other.write_text("simulation: {strides: 3}\nvalidation: {torso_speed: 3.0}\n"
                     "speeds: {start: 1.5, stop: 2.5, step: 0.1, seed: 2.0, search_min: 0.1, "
                     "search_max: 8.0}\n")
    grid = tmp_path / "grid.yaml"
    grid.write_text("grid: {intervals_single: 5, intervals_other: 2}\n")
    proc = snakemake("results/config.yaml", "-n", *base, str(other), cwd=tmp_path)
    assert proc.returncode == 0 and _job_count(proc.stdout, "solve_config") == 0, proc.stdout
    proc = snakemake("results/config.yaml", "-n", *base, str(grid), cwd=tmp_path)
    assert proc.returncode == 0 and _job_count(proc.stdout, "solve_config") == 1, proc.stdout

@pytest.mark.slow
def test_killed_run_resumes(tmp_path):
    """SIGKILL the test-config run mid-sweep; --rerun-incomplete finishes it cleanly."""
    _copy_repo(tmp_path)
    cmd = ["snakemake", "--cores", "2", "--configfile", "config/test.yaml"]
    proc = subprocess.Popen(cmd, cwd=tmp_path, start_new_session=True,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    solutions = tmp_path / "results" / "solutions"
    reports = tmp_path / "results" / "verify"

    def finished():
        # a solve whose verify job has started is one Snakemake recorded as complete; a
        # file renamed into place a moment before the kill may still count as incomplete
        # (its job's bookkeeping was cut), and then it is rightly solved again
        return [solutions / r.parent.name / (r.name.split(".txt")[0] + ".h5")
                for r in reports.rglob("*.txt*")]

    deadline = time.time() + 900
    while time.time() < deadline and (len(list(solutions.rglob("*.h5"))) < 2 or not finished()):
        time.sleep(2)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    done_before = {p: p.stat().st_mtime for p in finished()}
    assert done_before, "no solve finished before the kill"
    snakemake("--unlock", "--cores", "1", "--configfile", "config/test.yaml", cwd=tmp_path)
    proc = snakemake("--cores", "2", "--configfile", "config/test.yaml", "--rerun-incomplete",
                     cwd=tmp_path, timeout=1800)
    assert proc.returncode == 0, proc.stderr[-3000:]
    for p, mtime in done_before.items():
        assert p.stat().st_mtime == mtime, f"{p} was solved again"
    files = list(solutions.rglob("*.h5"))
    assert len(files) == 6 and not list(solutions.rglob("*.tmp"))
    for p in files:
        with h5py.File(p) as h5:
            assert h5.attrs["schema"] == "gallop.solution/1"
    assert (tmp_path / "results" / "tables" / "cot.csv").exists()
    assert (tmp_path / "results" / "figures" / "cot_vs_speed.png").exists()
