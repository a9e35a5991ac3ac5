"""The test config through a real (one-node, local) Slurm: `pytest -m cluster`."""

import re
import shutil
import subprocess

import pytest

from gallop.config import REPO_ROOT

pytestmark = pytest.mark.cluster


def test_test_config_runs_as_slurm_jobs(tmp_path):
    up = subprocess.run(["bash", str(REPO_ROOT / "tests" / "cluster" / "slurm-up.sh")],
                        capture_output=True, text=True)
    assert up.returncode == 0, up.stderr
    for name in ("Snakefile", "config.yaml", "config", "workflow"):
        src = REPO_ROOT / name
        (shutil.copytree if src.is_dir() else shutil.copy)(src, tmp_path / name)
    proc = subprocess.run(
        ["snakemake", "--profile", str(REPO_ROOT / "tests" / "cluster" / "profile"),
         "--configfile", "config/test.yaml"],
        cwd=tmp_path, capture_output=True, text=True, timeout=3600)
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, out[-4000:]
    job_ids = re.findall(r"SLURM jobid (\d+)", out)
    assert len(job_ids) >= 6, out[-4000:]  # 6 solves (plus verify, tables, figures)
    for report in (tmp_path / "results-test" / "verify").rglob("*.txt"):
        text = report.read_text()
        assert "FAIL" not in text.splitlines()[-1], f"{report}: {text}"
