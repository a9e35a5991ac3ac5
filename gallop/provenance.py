"""What a solution file records about how it was made, and when a stored point is valid.

The solver version is a hash of what determines a solution besides its solve config:
the code of the modules on the path from the URDF to the stored point (SOLVER_MODULES),
read as Python tokens without comments, docstrings or layout, so that editing the prose
re-solves nothing, and the versions of the numerical packages. The solve config hash
covers the config sections `gallop solve` reads, less keys that only change how a run
is shown or where its cache lives. A stored point is valid while both equal today's.

Public names: SOLVER_MODULES, SOLVER_PACKAGES, solver_version, solve_config_hash,
provenance, stored_point_state, stale_marker.
"""

import functools
import hashlib
import io
import json
import os
import subprocess
import token
import tokenize
from importlib import metadata
from pathlib import Path

import h5py

PACKAGE_DIR = Path(__file__).resolve().parent
# gallop.<name>: every module a solve, its acceptance check (verify) and its record pass through
SOLVER_MODULES = ("robot", "dynamics", "rnea_derivatives", "contact", "compiled", "derivatives",
                  "quadrature", "gaits", "guess", "transcription", "solve", "mirror", "metrics",
                  "verify", "study")
SOLVER_PACKAGES = ("casadi", "pin", "example-robot-data", "numpy", "scipy")
# solver keys that change neither the problem nor Ipopt's path
DISPLAY_KEYS = ("print_level", "cache_dir")


def code_tokens(source):
    """The tokens of Python `source` that carry meaning, as one string.

    Comments, blank lines and docstrings (a string that is a whole statement) are
    dropped; an f-string is kept as its source text, which Python 3.12 splits into
    parts where 3.11 has one token.
    """
    lines = source.splitlines(keepends=True)
    offsets = [0]
    for line in lines:
        offsets.append(offsets[-1] + len(line))
    text = "".join(lines)

    def span(start, end):
        return text[offsets[start[0] - 1] + start[1]:offsets[end[0] - 1] + end[1]]

    out, pending, fstring, depth = [], None, None, 0
    skip = {tokenize.COMMENT, tokenize.NL, tokenize.ENCODING}
    fstart, fend = getattr(token, "FSTRING_START", None), getattr(token, "FSTRING_END", None)
    at_statement_start = True
    for tok in tokenize.generate_tokens(io.StringIO(source).readline):
        if fstart is not None and tok.type == fstart:
            depth += 1
            fstring = fstring or tok.start
            continue
        if fend is not None and tok.type == fend:
            depth -= 1
            if depth == 0:
                out.append(span(fstring, tok.end))
                fstring, at_statement_start = None, False
            continue
        if depth or tok.type in skip:
            continue
        if pending is not None:  # a string opening a statement: a docstring if it ends it
            if tok.type != tokenize.NEWLINE:
                out.append(pending)
            pending = None
            if tok.type == tokenize.NEWLINE:
                at_statement_start = True
                continue
        if tok.type == tokenize.STRING and at_statement_start:
            pending, at_statement_start = tok.string, False
            continue
        out.append({tokenize.INDENT: "<indent>", tokenize.DEDENT: "<dedent>",
                    tokenize.NEWLINE: "\n"}.get(tok.type, tok.string))
        at_statement_start = tok.type in (tokenize.NEWLINE, tokenize.INDENT, tokenize.DEDENT)
    return " ".join(out)


@functools.cache
def solver_version():
    """16 hex digits: SOLVER_MODULES' code tokens and SOLVER_PACKAGES' versions."""
    digest = hashlib.sha256()
    for name in SOLVER_MODULES:
        digest.update(f"{name}\n{code_tokens((PACKAGE_DIR / f'{name}.py').read_text())}\n".encode())
    for dist in SOLVER_PACKAGES:
        digest.update(f"{dist}=={_version(dist)}\n".encode())
    return digest.hexdigest()[:16]


def solve_config_hash(config):
    """16 hex digits of the config sections a solution depends on (SOLVE_SECTIONS)."""
    from gallop.config import SOLVE_SECTIONS

    sections = {k: config[k] for k in SOLVE_SECTIONS}
    sections["solver"] = {k: v for k, v in sections["solver"].items() if k not in DISPLAY_KEYS}
    return hashlib.sha256(json.dumps(sections, sort_keys=True).encode()).hexdigest()[:16]


def _version(dist):
    try:
        return metadata.version(dist)
    except metadata.PackageNotFoundError:
        return None


def provenance(config):
    """The provenance record of a solve under `config` (SPEC 5)."""
    from gallop.config import solve_sections

    try:
        commit = subprocess.run(["git", "-C", str(PACKAGE_DIR), "rev-parse", "HEAD"],
                                capture_output=True, text=True, check=True).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        commit = "unknown"
    versions = {d: _version(d) for d in SOLVER_PACKAGES + ("h5py", "gallop")}
    return dict(solver_version=solver_version(), config_hash=solve_config_hash(config),
                versions=versions, git_commit=commit, config=solve_sections(config),
                mirrored=False)


def stored_point_state(path, config):
    """'missing', 'valid', or why the stored point at `path` is stale (a sentence).

    Reads only the file's provenance attribute, so a sweep's 496 files take a second.
    """
    path = Path(path)
    if not path.is_file():
        return "missing"
    try:
        with h5py.File(path, "r") as h5:
            prov = json.loads(h5.attrs.get("provenance", "{}"))
    except (OSError, ValueError) as exc:
        return f"unreadable ({exc})"
    if prov.get("solver_version") != solver_version():
        return f"solver version {prov.get('solver_version')}, not {solver_version()}"
    if prov.get("config_hash") != solve_config_hash(config):
        return f"solve config {prov.get('config_hash')}, not {solve_config_hash(config)}"
    return "valid"


def stale_marker(solution, marker, config):
    """For a stored point that is neither valid nor missing, the path of `marker`, a
    file holding why, written newer than the solution (an input that makes a workflow
    re-solve it by modification time); None otherwise."""
    state = stored_point_state(solution, config)
    if state in ("valid", "missing"):
        return None
    marker = Path(marker)
    text = state + "\n"
    if not (marker.is_file() and marker.read_text() == text
            and marker.stat().st_mtime_ns > Path(solution).stat().st_mtime_ns):
        marker.parent.mkdir(parents=True, exist_ok=True)
        marker.write_text(text)
        if marker.stat().st_mtime_ns <= Path(solution).stat().st_mtime_ns:  # a coarse clock
            os.utime(marker, ns=(Path(solution).stat().st_mtime_ns + 1,) * 2)
    return marker
