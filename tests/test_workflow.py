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
    for name in ("Snakefile", "config.yaml", "config", "workflow", "profiles"):
        src = REPO_ROOT / name
        (shutil.copytree if src.is_dir() else shutil.copy)(src, dst / name)


def _stored_point(path, config, **provenance):
    """A solution file of the test config's RG2 as `gallop solve` writes it, with
    `provenance` entries replaced, its verify report and its benchmark file."""
    import numpy as np

    from gallop.provenance import provenance as current
    from gallop.storage import write_solution

    n = 5
    rec = dict(t=np.linspace(0, 0.3, n), q=np.zeros((n, 18)), v=np.zeros((n, 18)),
               a=np.zeros((n, 18)), u=np.zeros((n, 12)), f=np.zeros((n, 4, 3)),
               contact=np.ones((n, 4), bool), domain=np.zeros(n, int), footfall=np.zeros((4, 2)),
               durations=np.full(8, 0.05), impulse=np.zeros((8, 4, 3)),
               attrs=dict(gait="RG2", speed=float(path.stem[1:]), success=True,
                          solver_status="Solve_Succeeded", cot=0.3, iterations=10,
                          solve_time_s=1.0, warm_start="cold",
                          provenance=dict(current(config), **provenance)))
    write_solution(path, rec, [f"c{i}" for i in range(18)], [f"j{i}" for i in range(12)])
    report = path.parents[2] / "verify" / "RG2" / f"{path.stem}.txt"
    report.parent.mkdir(parents=True, exist_ok=True)
    report.write_text(f"PASS {path}\n")
    bench = path.parents[2] / "benchmarks" / "solve" / "RG2" / f"{path.stem}.tsv"
    bench.parent.mkdir(parents=True, exist_ok=True)
    bench.write_text("s\th:m:s\tmax_rss\n1.0\t0:00:01\t100\n")


def _git(*args, cwd):
    subprocess.run(["git", *args], cwd=cwd, check=True, capture_output=True,
                   env=dict(os.environ, GIT_AUTHOR_NAME="t", GIT_AUTHOR_EMAIL="t@t",
                            GIT_COMMITTER_NAME="t", GIT_COMMITTER_EMAIL="t@t"))


def _solve_targets(stdout):
    return set(re.findall(r"^rule solve:\n(?:    .*\n)*?    output: (\S+)", stdout, re.M))


def test_fresh_clone_resolves_only_stale_points(tmp_path):
    """In a `git clone` (every file's modification time the checkout's), `snakemake -n`
    schedules no solve for a stored point of today's solver version and solve config,
    and re-solves one of another solve config and one of another solver version."""
    from gallop.config import load_config

    src = tmp_path / "src"
    src.mkdir()
    _copy_repo(src)
    config = load_config(REPO_ROOT / "config" / "test.yaml")
    solutions = src / "results-test" / "solutions" / "RG2"
    solutions.mkdir(parents=True)
    _stored_point(solutions / "v2.00.h5", config)
    _stored_point(solutions / "v2.10.h5", config, config_hash="0" * 16)
    _stored_point(solutions / "v1.90.h5", config, solver_version="0" * 16)
    _git("init", "-q", cwd=src)
    _git("add", ".", cwd=src)
    _git("commit", "-q", "-m", "stored points", cwd=src)
    clone = tmp_path / "clone"
    _git("clone", "-q", str(src), str(clone), cwd=tmp_path)
    proc = snakemake("-n", "--cores", "2", "--configfile", "config/test.yaml", cwd=clone)
    assert proc.returncode == 0, proc.stderr
    assert _solve_targets(proc.stdout) == {
        "results-test/solutions/RG2/v2.10.h5", "results-test/solutions/RG2/v1.90.h5",
        *(f"results-test/solutions/TG2/v{s}.h5" for s in ("1.90", "2.00", "2.10"))}, proc.stdout
    why = (clone / "results-test" / "stale" / "RG2" / "v2.10.txt").read_text()
    assert why.startswith("solve config 0000000000000000, not ")
    assert _job_count(proc.stdout, "verify") == 5  # the valid point's report stands


def test_config_files_keep_their_time_unless_changed(tmp_path):
    """The run's config files are rewritten only when their content changes: editing the
    simulation leaves the solve config's file (and its modification time) alone."""
    _copy_repo(tmp_path)
    base = ("-n", "--cores", "1", "--configfile", "config/test.yaml")
    assert snakemake(*base, cwd=tmp_path).returncode == 0
    results = tmp_path / "results-test"
    solve_cfg, full_cfg = results / "config.yaml", results / "config-full.yaml"
    before = solve_cfg.stat().st_mtime_ns, full_cfg.read_text()
    other = tmp_path / "other.yaml"
    other.write_text("simulation: {strides: 3}\n")
    assert snakemake(*base, str(other), cwd=tmp_path).returncode == 0
    assert solve_cfg.stat().st_mtime_ns == before[0] and full_cfg.read_text() != before[1]


@pytest.mark.slow
def test_killed_run_resumes(tmp_path):
    """SIGKILL the test-config run mid-sweep; --rerun-incomplete finishes it cleanly."""
    _copy_repo(tmp_path)
    cmd = ["snakemake", "--cores", "2", "--configfile", "config/test.yaml"]
    proc = subprocess.Popen(cmd, cwd=tmp_path, start_new_session=True,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    solutions = tmp_path / "results-test" / "solutions"
    reports = tmp_path / "results-test" / "verify"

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
    assert (tmp_path / "results-test" / "tables" / "cot.csv").exists()
    assert (tmp_path / "results-test" / "figures" / "cot_vs_speed.png").exists()


def test_report_renders(tmp_path):
    """`snakemake --report` of a finished run, as the README runs it: its dependencies
    (pygments) come with the project's install."""
    (tmp_path / "Snakefile").write_text(
        'rule table:\n    output: report("t.csv", caption="c.rst", category="Tables")\n'
        '    shell: "echo a,b > {output}"\n')
    (tmp_path / "c.rst").write_text("A table.\n")
    assert snakemake("--cores", "1", cwd=tmp_path).returncode == 0
    proc = snakemake("--report", "report.html", "--cores", "1", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr[-2000:]
    assert "t.csv" in (tmp_path / "report.html").read_text()
