"""Ctrl-C while cases fly: every long call answers SIGINT with KeyboardInterrupt within a
second (the docstrings' promise), inside terminal-point reference building too, and an interrupted
campaign keeps what it wrote and resumes to the run an uninterrupted command line makes.

Each case runs in a child interpreter whose timer thread sends SIGINT to its own process
2 s into the call and measures the delay to the exception. Each call is sized to take
about 10 s or more uninterrupted on a 2-core machine (3 ms a predictor-corrector case to
3,000 km): a call that ends before the signal fails the test as "make it longer" rather
than passing vacuously."""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

import reentry
from conftest import cli

# The bound under test (the issue's); our measured delays are tenths of a second.
ANSWER_S = 1.0

CHILD = """
import json, os, signal, sys, threading, time
import numpy as np
import reentry

sent = []

def interrupt():
    sent.append(time.monotonic())
    os.kill(os.getpid(), signal.SIGINT)

threading.Timer(2.0, interrupt).start()
try:
{work}
    print(json.dumps({{"finished": True}}))
except KeyboardInterrupt as e:
    print(json.dumps({{"delay_s": time.monotonic() - sent[0], "message": str(e)}}))
"""


def interrupted(work: str, tmp_path: Path) -> dict:
    """Runs `work` (statements) in a child interpreter interrupted 2 s in: what it printed."""
    script = tmp_path / "child.py"
    script.write_text(CHILD.format(work=textwrap.indent(textwrap.dedent(work), "    ")))
    p = subprocess.run([sys.executable, str(script)], capture_output=True, text=True,
                       timeout=600)
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout.strip().splitlines()[-1])
    assert "finished" not in out, "the call ended before the signal: make it longer"
    return out


# 12,000 guided rows: about 18 s on two cores (3 ms a case), and no slice boundary to poll at.
GUIDED_ROWS = """
reentry.fly_many({"gamma_deg": np.full(12000, -6.13)}, vehicle="truncated-sphere",
                 alpha_deg=-20, guidance="predictor-corrector", target_downrange_km=3000)
"""

# 1,000 distinct terminal-point targets: 1,000 references to build (about 27 s) before any
# row flies.
REFERENCE_ROWS = """
reentry.fly_many({"target_downrange_km": np.linspace(2000.0, 4000.0, 1000)},
                 vehicle="truncated-sphere", alpha_deg=-20, gamma_deg=-6.13,
                 guidance="terminal-point")
"""

# One guided case 6,000 times: about 18 s on one core.
REPEAT = """
reentry.fly("truncated-sphere", -20, -6.13, guidance="predictor-corrector",
            target_downrange_km=3000, repeat=6000)
"""


@pytest.mark.parametrize("work", [GUIDED_ROWS, REFERENCE_ROWS, REPEAT],
                         ids=["fly_many-guided", "fly_many-terminal-point-references",
                              "fly-repeat"])
def test_fly_answers_ctrl_c(work, tmp_path):
    out = interrupted(work, tmp_path)
    assert out["delay_s"] < ANSWER_S, out


# Guided campaigns: two batches of 3,000 predictor-corrector cases (about 9 s each on a
# core, both in flight at 2 s), and 1,000 terminal-point targets whose references take about 27 s.
GUIDED_SPEC = """
name = "py-guided-long"
seed = 3
vehicles = ["truncated-sphere"]

[design]
kind = "monte-carlo"
samples = 6000

[factors]
alpha_deg = -20.0
gamma_deg = -6.13
target_downrange_km = 3000.0

[guidance]
law = "predictor-corrector"

[dispersions]
density_scale_pct = { distribution = "normal", sd = 5.0 }
gamma_deg = { distribution = "normal", sd = 0.05 }

[output]
batch_size = 3000
"""

REFERENCE_SPEC = """
name = "py-terminal-point-targets"
seed = 3
vehicles = ["truncated-sphere"]

[design]
kind = "grid"

[factors]
alpha_deg = -20.0
gamma_deg = -6.13
target_downrange_km = { start = 2000.0, stop = 4000.0, count = 1000 }

[guidance]
law = "terminal-point"

[output]
batch_size = 500
"""


def run_interrupted(spec_text: str, tmp_path: Path) -> tuple:
    spec = tmp_path / "spec.toml"
    spec.write_text(spec_text)
    out = tmp_path / "out"
    got = interrupted(f"reentry.run({str(spec)!r}, output={str(out)!r}, progress=False)",
                      tmp_path)
    assert got["delay_s"] < ANSWER_S, got
    assert "flown batches are kept" in got["message"], got
    return spec, out


def test_run_of_long_guided_batches_answers_ctrl_c_and_resumes(tmp_path):
    spec, out = run_interrupted(GUIDED_SPEC, tmp_path)
    # Both batches were in flight: neither is written in part.
    assert not list((out / "cases").glob("*.parquet"))
    # Resumed, it holds what an uninterrupted command-line run holds.
    reentry.run(spec, output=out, progress=False)
    whole = tmp_path / "cli"
    cli("run", str(spec), "--output", str(whole), "--quiet")
    mine, theirs = reentry.read(out), reentry.read(whole)
    assert mine.num_rows == 6000
    assert mine.replace_schema_metadata(None).equals(theirs.replace_schema_metadata(None))


def test_run_building_terminal_point_references_answers_ctrl_c(tmp_path):
    _, out = run_interrupted(REFERENCE_SPEC, tmp_path)
    # Stopped inside the references: no table of them, no batch.
    assert not (out / "guidance-reference.parquet").exists()
    assert not list((out / "cases").glob("*.parquet"))
