"""The text report of `gallop verify` for a solution file (the workflow's verify output).

Public names: verify_report.
"""

from gallop.config import load_config, merge
from gallop.storage import read_solution
from gallop.verify import format_checks, verify_solution


def verify_report(path, config_path=None):
    """(report text, passed) of every check on the solution at `path`.

    Without `config_path` the file's own study is used (its provenance config), with
    today's defaults for keys added since: a file made before a new check is judged by
    it, not rejected.
    """
    sol = read_solution(path)
    prov = sol["attrs"].get("provenance") or {}
    config = load_config(config_path)
    if isinstance(prov, dict) and prov.get("config") and not config_path:
        config = merge(config, prov["config"])
    checks, derived = verify_solution(sol, config)
    failed = [c for c in checks if not c.ok]
    status = "PASS" if not failed else f"FAIL ({len(failed)} checks)"
    text = (f"{format_checks(checks)}\n{status} {path}: impact energy absorbed "
            f"{derived['impact_energy_loss_J']:.3f} J")
    return text, not failed
