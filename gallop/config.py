"""Loading and checking the study configuration.

Public names: REPO_ROOT, DEFAULT_CONFIG, SCHEMA_PATH, SOLVE_SECTIONS, load_config,
validate_config, merge, speed_grid, solve_sections, write_config.
"""

import copy
from pathlib import Path

import yaml

from gallop.errors import ConfigError

REPO_ROOT = Path(__file__).resolve().parents[1]
DEFAULT_CONFIG = REPO_ROOT / "config.yaml"
SCHEMA_PATH = REPO_ROOT / "workflow" / "schemas" / "config.schema.yaml"

# what `gallop solve` reads: the sections a solution depends on (speeds: the search range
# only, so that widening the sweep keeps its solved speeds)
SOLVE_SECTIONS = ("model", "bounds", "grid", "objective", "guess", "solver", "verify")


def merge(base, override):
    """Return `base` with `override` merged in recursively (override wins)."""
    out = copy.deepcopy(base)
    for key, value in override.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = merge(out[key], value)
        else:
            out[key] = copy.deepcopy(value)
    return out


def _read_yaml(path):
    path = Path(path)
    if not path.is_file():
        raise ConfigError(f"config file not found: {path}")
    try:
        data = yaml.safe_load(path.read_text()) or {}
    except yaml.YAMLError as exc:
        raise ConfigError(f"config file {path} is not valid YAML: {exc}") from exc
    if not isinstance(data, dict):
        raise ConfigError(f"config file {path} must hold a mapping at the top level")
    return data


def validate_config(config):
    """Check `config` against the schema and the cross-key rules; raise ConfigError."""
    import jsonschema

    schema = yaml.safe_load(SCHEMA_PATH.read_text())
    errors = sorted(jsonschema.Draft202012Validator(schema).iter_errors(config), key=str)
    if errors:
        err = errors[0]
        where = "/".join(str(p) for p in err.absolute_path) or "<top>"
        raise ConfigError(f"config key '{where}': {err.message}")
    sp = config["speeds"]
    if not sp["start"] <= sp["seed"] <= sp["stop"]:
        raise ConfigError(f"config key 'speeds': seed {sp['seed']} outside [start, stop]")
    if not (sp["search_min"] <= sp["start"] and sp["stop"] <= sp["search_max"]):
        raise ConfigError("config key 'speeds': sweep outside [search_min, search_max]")
    for key in ("base_z", "hip_deg", "thigh_deg", "calf_deg", "domain_duration"):
        lo, hi = config["bounds"][key]
        if lo >= hi:
            raise ConfigError(f"config key 'bounds/{key}': lower {lo} not below upper {hi}")
    return config


def load_config(path=None, overrides=()):
    """Read the default config, merge each file of `overrides` over it, validate.

    Parameters
    ----------
    path : path-like, optional
        A config file merged over the repository's config.yaml (a complete file or
        only the keys it changes).
    overrides : sequence of path-like
        More files merged over those, in order.
    """
    config = _read_yaml(DEFAULT_CONFIG)
    for extra in ([path] if path else []) + list(overrides):
        config = merge(config, _read_yaml(extra))
    return validate_config(config)


def speed_grid(speeds):
    """Sweep speeds (m/s) from `speeds` = {start, stop, step}, rounded to 2 decimals."""
    n = int(round((speeds["stop"] - speeds["start"]) / speeds["step"])) + 1
    return [round(speeds["start"] + i * speeds["step"], 2) for i in range(n)]


def solve_sections(config):
    """The part of `config` a solution depends on (SOLVE_SECTIONS, the speed search range).

    Merged over the repository's config.yaml it gives back `config`'s solve. A run's
    solve jobs read only this, so editing another section (simulation, figure speeds,
    the sweep's start and stop) re-solves nothing.
    """
    sp = config["speeds"]
    out = {"speeds": {"search_min": sp["search_min"], "search_max": sp["search_max"]}}
    return dict(out, **{k: copy.deepcopy(config[k]) for k in SOLVE_SECTIONS})


def write_config(config, path, only_if_changed=False):
    """Write `config` as YAML, atomically, once it validates merged over the default;
    with `only_if_changed`, leave a file of the same content as it is (its mtime too)."""
    from gallop.storage import atomic_path

    validate_config(merge(_read_yaml(DEFAULT_CONFIG), config))
    text = yaml.safe_dump(dict(config), sort_keys=False)
    path = Path(path)
    if only_if_changed and path.is_file() and path.read_text() == text:
        return
    with atomic_path(path) as tmp:
        Path(tmp).write_text(text)
