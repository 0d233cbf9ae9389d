"""Shared fixtures: the `reentry` command the package is compared with, and small campaign
specs written for the tests."""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]


def _binary() -> Path:
    given = os.environ.get("REENTRY_BIN")
    if given:
        return Path(given)
    target = Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target"))
    for profile in ("ci", "release"):
        p = target / profile / "reentry"
        if p.exists():
            return p
    pytest.exit("no reentry binary: build it (cargo build --profile ci) or set REENTRY_BIN", 2)


BIN = _binary()


def cli(*args: str, check: bool = True) -> subprocess.CompletedProcess:
    """Runs the `reentry` command; its stdout and stderr as text."""
    return subprocess.run(
        [str(BIN), *args], capture_output=True, text=True, check=check, timeout=600
    )


def cli_json(*args: str):
    return json.loads(cli(*args).stdout)


# Unguided, every dispersion drawn (the density profile too), three vehicles, several parts.
DISPERSED_SPEC = """
name = "py-dispersed"
seed = 11
vehicles = ["sphere-cone-45", "sphere-cone-60", "truncated-sphere"]

[design]
kind = "latin-hypercube"
samples = 30

[factors]
alpha_deg = { distribution = "uniform", min = -25.0, max = -5.0 }
gamma_deg = { distribution = "uniform", min = -7.0, max = -5.5 }
bank_deg = [0.0, 30.0]

[dispersions]
density_scale_pct = { distribution = "normal", sd = 5.0 }
density_profile = true
mass_pct = { distribution = "normal", sd = 1.0 }
cd_pct = { distribution = "normal", sd = 3.0 }
cl_pct = { distribution = "normal", sd = 5.0 }
gamma_deg = { distribution = "normal", sd = 0.05 }
velocity_m_s = { distribution = "normal", sd = 5.0 }
heading_deg = { distribution = "normal", sd = 0.1 }
parachute_cd_pct = { distribution = "uniform", min = -10.0, max = 10.0 }

[output]
batch_size = 25
"""

# Both laws on the same dispersed cases, two targets.
GUIDED_SPEC = """
name = "py-guided"
seed = 5
vehicles = ["truncated-sphere"]

[design]
kind = "latin-hypercube"
samples = 4

[factors]
alpha_deg = -20.0
gamma_deg = -6.13
target_downrange_km = [2000.0, 3500.0]

[guidance]
law = ["predictor-corrector", "terminal-point"]

[dispersions]
density_scale_pct = { distribution = "normal", sd = 5.0 }
mass_pct = { distribution = "normal", sd = 1.0 }
gamma_deg = { distribution = "normal", sd = 0.05 }

[output]
batch_size = 4
"""


@pytest.fixture(scope="session")
def specs(tmp_path_factory) -> dict:
    d = tmp_path_factory.mktemp("specs")
    out = {}
    for name, text in (("dispersed", DISPERSED_SPEC), ("guided", GUIDED_SPEC)):
        p = d / f"{name}.toml"
        p.write_text(text)
        out[name] = p
    return out


@pytest.fixture(scope="session")
def cli_runs(specs, tmp_path_factory) -> dict:
    """Each spec run once by the command line, into its own directory."""
    d = tmp_path_factory.mktemp("cli-runs")
    out = {}
    for name, spec in specs.items():
        target = d / name
        cli("run", str(spec), "--output", str(target), "--quiet")
        out[name] = target
    return out
