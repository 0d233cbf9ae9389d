"""The Python package against the `reentry` command: the same options give the same fields
and values, bit for bit; campaigns run, read and report as the command's do; bad input is
refused with the documented exceptions."""

from __future__ import annotations

import math
import shutil
import signal
import subprocess
import sys
import textwrap
import warnings
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq
import pytest

import reentry
from conftest import REPO, cli, cli_json

# Every vehicle and every option of `reentry case` at least once.
CASES = [
    dict(vehicle="truncated-sphere", alpha_deg=-20, gamma_deg=-6.13),
    dict(vehicle="sphere-cone-45", alpha_deg=10, gamma_deg=-7, heading_deg=-178.7,
         latitude_deg=30, longitude_deg=400),
    dict(vehicle="sphere-cone-60", alpha_deg=-15, gamma_deg=-5.5, mass_kg=9000, bank_deg=30,
         integrator="rk4", dt_s=0.05),
    dict(vehicle="custom", cd=1.3, cl=-0.4, area_m2=20, nose_radius_m=5, alpha_deg=0,
         gamma_deg=-6),
    dict(vehicle="truncated-sphere", alpha_deg=-20, gamma_deg=-6.13, radiative="tauber-sutton",
         full_descent=True, no_rotation=True, rtol=1e-8),
    dict(vehicle="truncated-sphere", alpha_deg=-20, gamma_deg=-6.13, heating_k=1.8e-4,
         g_limit=8, velocity_m_s=10500, altitude_m=121000),
    dict(vehicle="truncated-sphere", alpha_deg=-20, gamma_deg=-6.13,
         guidance="predictor-corrector", target_downrange_km=3000, target_crossrange_km=20),
    dict(vehicle="truncated-sphere", alpha_deg=-20, gamma_deg=-6.13, guidance="apollo",
         target_downrange_km=3000, bank_rate_deg_s=15),
    dict(vehicle="sphere-cone-60", alpha_deg=-20, gamma_deg=-6.13, guidance="predictor-corrector",
         target_latitude_deg=1, target_longitude_deg=25, cycle_s=2, final_bank_deg=60,
         g_limiter_fraction=0.9, bank_accel_deg_s2=5),
    # Every guidance setting of the spec, and the dispersions, as keywords and as flags.
    dict(vehicle="truncated-sphere", alpha_deg=-20, gamma_deg=-6.13, heading_deg=37,
         latitude_deg=20, guidance="predictor-corrector", target_downrange_km=3000,
         activation_g=0.1, end_speed_m_s=1000, predictor_step_s=4, max_predictions=6,
         deadband_high_deg=1, deadband_low_deg=0.01, estimator_gain=0.2, min_bank_deg=10,
         q_limit_pa=30000, density_scale=1.1, d_cl_pct=5, d_cd_pct=-2, d_mass_pct=1,
         d_gamma_deg=-0.05, d_velocity_m_s=10, d_heading_deg=0.5, d_parachute_cd_pct=3),
]


def flags(options: dict) -> list:
    out = []
    for k, v in options.items():
        flag = "--" + k.replace("_", "-")
        if v is True:
            out.append(flag)
        else:
            out += [flag, str(v)]
    return out


@pytest.mark.parametrize("options", CASES, ids=lambda o: "-".join(f"{k}={v}" for k, v in o.items())[:80])
def test_fly_equals_case_json(options):
    mine = reentry.fly(**options)
    theirs = cli_json("case", *flags(options), "--json")
    assert mine == theirs  # every field, every value, exactly
    assert mine["status"] in ("landed", "skip_out", "time_limit", "failed")


@pytest.mark.parametrize("options", [
    dict(vehicle="truncated-sphere", alpha_deg=-3.52, gamma_deg=-6.13, heading_deg=40,
         latitude_deg=20),
    CASES[7],
], ids=["unguided", "apollo"])
def test_fly_returns_the_time_history_reentry_case_writes(options, tmp_path):
    out = tmp_path / "history.parquet"
    mine = reentry.fly(**options, trajectory=True, trajectory_interval_s=2.5)
    history = mine.pop("trajectory")
    theirs = cli_json("case", *flags(options), "--json", "--trajectory", str(out),
                      "--trajectory-interval-s", "2.5")
    assert mine == theirs
    written = pq.read_table(out)
    assert history.schema.equals(written.schema, check_metadata=False)
    for name in history.column_names:  # every sample, every column, exactly
        assert history.column(name).to_pylist() == written.column(name).to_pylist(), name
    times = history.column("time_s").to_pylist()
    # Every 2.5 s from the entry interface, and the splashdown last.
    assert sum(1 for t in times if abs(t / 2.5 - round(t / 2.5)) < 1e-9) == \
        math.floor(mine["splash_time_s"] / 2.5) + 1
    assert times[-1] == mine["splash_time_s"]
    for name in ("altitude_m", "velocity_m_s", "gamma_deg", "latitude_deg", "longitude_deg",
                 "bank_deg", "load_factor_g", "heat_rate_w_cm2", "dynamic_pressure_pa"):
        assert name in history.column_names


def test_fly_trajectory_options_are_checked():
    with pytest.raises(ValueError, match="trajectory_interval_s applies with trajectory=True"):
        reentry.fly("truncated-sphere", -20, -6.13, trajectory_interval_s=1)
    with pytest.raises(ValueError, match="must be in"):
        reentry.fly("truncated-sphere", -20, -6.13, trajectory=True, trajectory_interval_s=0)
    with pytest.raises(ValueError, match=r"\[0.01, 1e6\] s"):
        reentry.fly("truncated-sphere", -20, -6.13, trajectory=True, trajectory_interval_s=1e-9)
    with pytest.raises(ValueError, match="leave repeat at 1"):
        reentry.fly("truncated-sphere", -20, -6.13, trajectory=True, repeat=3)


def test_fly_repeat_adds_the_median_time():
    r = reentry.fly("truncated-sphere", -20, -6.13, repeat=3)
    assert r["repeat"] == 3 and r["median_time_per_trajectory_us"] > 0


def design_columns(table: pa.Table, names) -> dict:
    cols = {n: table.column(n) for n in names if n in table.column_names}
    return cols


INPUTS = ["case_id", "design_index", "vehicle", "alpha_deg", "gamma_deg", "bank_deg",
          "density_scale", "d_mass_pct", "d_cd_pct", "d_cl_pct", "d_gamma_deg",
          "d_velocity_m_s", "d_heading_deg", "d_parachute_cd_pct", "density_perturbation",
          "target_downrange_km", "target_crossrange_km"]


def same_rows(a: pa.Table, b: pa.Table):
    assert a.column_names == b.column_names
    assert a.num_rows == b.num_rows
    for name in a.column_names:
        x, y = a.column(name).to_pylist(), b.column(name).to_pylist()
        assert x == y, f"column {name} differs"


def test_fly_many_equals_the_campaign_table(cli_runs):
    campaign = reentry.read(cli_runs["dispersed"])
    assert campaign.num_rows == 90
    flown = reentry.fly_many(design_columns(campaign, INPUTS))
    same_rows(flown.replace_schema_metadata(None), campaign.replace_schema_metadata(None))


def test_fly_many_flies_both_laws_as_the_campaign(cli_runs):
    campaign = reentry.read(cli_runs["guided"])
    assert campaign.num_rows == 8
    cols = design_columns(campaign, INPUTS)
    cols["guidance"] = campaign.column("guidance_law")
    flown = reentry.fly_many(cols)
    same_rows(flown.replace_schema_metadata(None), campaign.replace_schema_metadata(None))
    assert set(flown.column("guidance_law").to_pylist()) == {
        "predictor-corrector", "terminal-point"}


def test_fly_many_takes_pandas_and_dicts_and_keywords():
    import numpy as np
    import pandas as pd

    gammas = np.linspace(-7.0, -5.5, 7)
    from_dict = reentry.fly_many({"gamma_deg": gammas}, vehicle="sphere-cone-45", alpha_deg=-10)
    from_pandas = reentry.fly_many(
        pd.DataFrame({"gamma_deg": gammas, "vehicle": "sphere-cone-45", "alpha_deg": -10.0})
    )
    same_rows(from_dict, from_pandas)
    one = [reentry.fly("sphere-cone-45", -10, g) for g in gammas]
    assert from_dict.column("g_max_entry").to_pylist() == [r["g_max_entry"] for r in one]
    assert from_dict.column("case_id").to_pylist() == list(range(7))
    # A null means "not given": the keyword's value.
    t = reentry.fly_many(pa.table({"alpha_deg": pa.array([-5.0, None])}),
                         vehicle="truncated-sphere", alpha_deg=-20, gamma_deg=-6.13)
    assert t.column("alpha_deg").to_pylist() == [-5.0, -20.0]


def test_a_renamed_option_still_works_and_names_the_new_one():
    base = dict(vehicle="truncated-sphere", alpha_deg=-20, gamma_deg=-6.13,
                guidance="predictor-corrector", target_downrange_km=3000)
    new = reentry.fly(**base, cycle_s=2)
    assert new["miss_km"] != reentry.fly(**base)["miss_km"]  # the setting takes effect
    with pytest.warns(DeprecationWarning, match="`guidance_cycle_s` is now `cycle_s`"):
        old = reentry.fly(**base, guidance_cycle_s=2)
    assert old == new
    with pytest.raises(TypeError, match="old name of `cycle_s`"):
        reentry.fly(**base, guidance_cycle_s=2, cycle_s=2)
    # As a column of fly_many, and as one of its keywords.
    with pytest.warns(DeprecationWarning, match="`guidance_cycle_s` is now `cycle_s`"):
        t = reentry.fly_many({"guidance_cycle_s": [2.0], "alpha_deg": [-20.0]},
                             **{k: v for k, v in base.items() if k != "alpha_deg"})
    assert t.column("miss_km").to_pylist() == [new["miss_km"]]
    with pytest.warns(DeprecationWarning):
        t = reentry.fly_many({"alpha_deg": [-20.0]}, guidance_cycle_s=2,
                             **{k: v for k, v in base.items() if k != "alpha_deg"})
    assert t.column("miss_km").to_pylist() == [new["miss_km"]]


def test_fly_many_edge_cases():
    empty = reentry.fly_many({"gamma_deg": []}, vehicle="truncated-sphere", alpha_deg=-20)
    assert empty.num_rows == 0 and "g_max_entry" in empty.column_names
    cases = {"gamma_deg": [-6.0, -6.5, -7.0], "vehicle": ["sphere-cone-45", None, "custom"]}
    shape = {k: [None, None, v] for k, v in
             (("cd", 1.2), ("cl", 0.3), ("area_m2", 5.0), ("nose_radius_m", 2.0))}
    one = reentry.fly_many({**cases, **shape}, threads=1, vehicle="sphere-cone-60", alpha_deg=-10)
    assert one.column("vehicle").to_pylist() == ["sphere-cone-45", "sphere-cone-60", "custom"]
    assert one.column("c_d").to_pylist()[2] == 1.2
    both = reentry.fly_many({**cases, **shape}, vehicle="sphere-cone-60", alpha_deg=-10)
    same_rows(one, both)
    with pytest.raises(reentry.OptionError, match="row 0: cd, cl, area_m2 and nose_radius_m "
                       "apply to vehicle custom only"):
        # The custom shape's keywords meet a built-in vehicle in row 0.
        reentry.fly_many(cases, vehicle="sphere-cone-60", alpha_deg=-10, cd=1.2)
    with pytest.raises(ValueError, match="threads 0"):
        reentry.fly_many(cases, threads=0, alpha_deg=-10)


def test_fly_many_refuses_bad_input_by_name():
    with pytest.raises(ValueError, match=r"unknown column `gama_deg` \(did you mean `gamma_deg`\?\)"):
        reentry.fly_many({"gama_deg": [-6.0]}, vehicle="truncated-sphere", alpha_deg=-20)
    with pytest.raises(ValueError, match="no `gamma_deg`"):
        reentry.fly_many({"alpha_deg": [-6.0]}, vehicle="truncated-sphere")
    with pytest.raises(reentry.OptionError) as e:
        reentry.fly_many({"gamma_deg": [-6.0, -6.5, -95.0]}, vehicle="truncated-sphere",
                         alpha_deg=-20)
    assert e.value.row == 2 and e.value.option == "gamma_deg"
    assert "row 2: gamma_deg -95: must satisfy |gamma| < 90" in str(e.value)
    with pytest.raises(TypeError, match="vehicle: expected a string"):
        reentry.fly_many({"vehicle": [1.0]}, alpha_deg=-20, gamma_deg=-6)
    with pytest.raises(TypeError, match="single value"):
        reentry.fly_many({"gamma_deg": -6.0}, vehicle="truncated-sphere", alpha_deg=-20)
    with pytest.raises(ValueError, match="expected 76 values"):
        reentry.fly_many({"gamma_deg": [-6.0], "density_perturbation": [[0.0] * 5]},
                         vehicle="truncated-sphere", alpha_deg=-20)
    with pytest.raises(reentry.OptionError, match="d_mass_pct -100: must be in"):
        reentry.fly_many({"gamma_deg": [-6.0], "d_mass_pct": [-100.0]},
                         vehicle="truncated-sphere", alpha_deg=-20)


def test_fly_many_names_a_nan_and_its_row():
    import numpy as np

    # A NaN is a value, refused by name and row, even where a keyword gives the option.
    with pytest.raises(reentry.OptionError) as e:
        reentry.fly_many({"alpha_deg": np.array([-5.0, np.nan])}, vehicle="truncated-sphere",
                         alpha_deg=-20, gamma_deg=-6.13)
    assert e.value.row == 1 and e.value.option == "alpha_deg"
    assert "row 1: alpha_deg NaN: must satisfy |alpha| < 90" in str(e.value)
    with pytest.raises(reentry.OptionError, match=r"row 0: gamma_deg NaN: must satisfy \|gamma\| < 90"):
        reentry.fly_many({"gamma_deg": np.array([np.nan])}, vehicle="truncated-sphere",
                         alpha_deg=-20)
    with pytest.raises(TypeError, match=r"column `vehicle`, row 1: NaN where the column's first "
                       "value is a string; every row needs a string, or None"):
        reentry.fly_many({"vehicle": ["truncated-sphere", float("nan")], "gamma_deg": [-6.0, -6.0]},
                         vehicle="sphere-cone-45", alpha_deg=-20)
    with pytest.raises(TypeError, match="row 0: vehicle: expected a string, got NaN"):
        reentry.fly_many({"vehicle": np.array([np.nan])}, alpha_deg=-20, gamma_deg=-6.13)
    # A null is "not given": without a keyword, the row says so.
    with pytest.raises(TypeError, match="row 1: no alpha_deg: its column is null in this row, "
                       "and no keyword gives it"):
        reentry.fly_many(pa.table({"alpha_deg": pa.array([-5.0, None])}),
                         vehicle="truncated-sphere", gamma_deg=-6.13)


def test_run_refuses_an_unusable_output_before_writing(specs, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    for output, why in (("", "is empty"), ("  ", "is blank"), ("a\0b", "holds a NUL")):
        with pytest.raises(ValueError, match=why):
            reentry.run(specs["dispersed"], output=output, progress=False)
    assert list(tmp_path.iterdir()) == []


def test_fly_refuses_bad_options_by_name():
    with pytest.raises(reentry.OptionError) as e:
        reentry.fly("truncated-sphere", -20, -6.13, guidance="apollo")
    assert e.value.option == "guidance" and e.value.row is None
    assert "needs a target: target_downrange_km" in str(e.value)
    with pytest.raises(reentry.OptionError, match="dt_s 0.1: applies to integrator rk4 only"):
        reentry.fly("truncated-sphere", -20, -6.13, dt_s=0.1)
    with pytest.raises(TypeError, match=r"unknown option `gama_deg` \(did you mean `gamma_deg`\?\)"):
        reentry.fly("truncated-sphere", -20, -6.13, gama_deg=1)
    with pytest.raises(TypeError, match="full_descent: expected True or False"):
        reentry.fly("truncated-sphere", -20, -6.13, full_descent="yes")
    with pytest.raises(reentry.OptionError, match="unknown vehicle"):
        reentry.fly("nope", -20, -6.13)
    # The command line says the same, naming its flag.
    printed = cli("case", "--vehicle", "truncated-sphere", "--alpha-deg", "-20", "--gamma-deg",
                  "-95", check=False)
    assert printed.returncode == 2 and "--gamma-deg -95: must satisfy |gamma| < 90" in printed.stderr


def test_fly_many_is_interrupted_by_ctrl_c(tmp_path):
    script = tmp_path / "long.py"
    script.write_text(textwrap.dedent("""
        import sys, numpy as np, reentry
        print("start", flush=True)
        reentry.fly_many({"gamma_deg": np.full(2_000_000, -6.13)},
                         vehicle="truncated-sphere", alpha_deg=-20)
        print("finished", flush=True)
    """))
    p = subprocess.Popen([sys.executable, str(script)], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
    assert p.stdout.readline().strip() == "start"
    import time
    time.sleep(3.0)  # into the flight (2e6 cases take minutes)
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=120)
    assert "finished" not in out
    assert "KeyboardInterrupt" in err, err


def test_run_and_read_equal_the_command_line(specs, cli_runs, tmp_path):
    out = reentry.run(specs["dispersed"], output=tmp_path / "py", progress=False)
    assert Path(out) == tmp_path / "py"
    mine, theirs = reentry.read(out), reentry.read(cli_runs["dispersed"])
    same_rows(mine.replace_schema_metadata(None), theirs.replace_schema_metadata(None))
    # A second run finds everything done and changes nothing.
    assert reentry.run(specs["dispersed"], output=out, progress=False) == out
    same_rows(reentry.read(out), mine)


def test_run_is_interrupted_and_resumes(specs, cli_runs, tmp_path):
    spec = tmp_path / "long.toml"
    spec.write_text(
        (specs["dispersed"].read_text())
        .replace("samples = 30", "samples = 20000")
        .replace("batch_size = 25", "batch_size = 2000")
        .replace('name = "py-dispersed"', 'name = "py-long"')
    )
    script = tmp_path / "run.py"
    out = tmp_path / "out"
    script.write_text(textwrap.dedent(f"""
        import reentry
        print("start", flush=True)
        reentry.run({str(spec)!r}, output={str(out)!r}, progress=True)
        print("finished", flush=True)
    """))
    p = subprocess.Popen([sys.executable, str(script)], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
    assert p.stdout.readline().strip() == "start"
    import time
    time.sleep(1.0)  # into the flight (60,000 cases take seconds)
    p.send_signal(signal.SIGINT)
    stdout, err = p.communicate(timeout=300)
    assert "finished" not in stdout
    assert "KeyboardInterrupt" in err and "flown batches are kept" in err, err
    with pytest.raises(reentry.CampaignError) as e:
        reentry.read(out)
    assert e.value.exit_code == 2
    # The batches written before Ctrl-C are kept as they are: the resumed run flies the others.
    kept = {p.name: (p.stat().st_ino, p.stat().st_mtime_ns) for p in (out / "cases").glob("*.parquet")}
    assert 0 < len(kept) < 30
    # Resumed to the end, it holds what an uninterrupted command-line run holds.
    reentry.run(spec, output=out, progress=False)
    for name, stamp in kept.items():
        p = out / "cases" / name
        assert (p.stat().st_ino, p.stat().st_mtime_ns) == stamp, name
    whole = tmp_path / "cli"
    cli("run", str(spec), "--output", str(whole), "--quiet")
    same_rows(reentry.read(out).replace_schema_metadata(None),
              reentry.read(whole).replace_schema_metadata(None))


def test_read_refuses_a_damaged_campaign(cli_runs, tmp_path):
    d = tmp_path / "damaged"
    shutil.copytree(cli_runs["dispersed"], d)
    part = sorted((d / "cases").glob("*.parquet"))[1]
    data = bytearray(part.read_bytes())
    data[len(data) // 2] ^= 0xFF
    part.write_bytes(bytes(data))
    with pytest.raises(reentry.CampaignError) as e:
        reentry.read(d)
    assert e.value.exit_code == 2 and "incomplete" in str(e.value)
    with pytest.raises(reentry.CampaignError):
        reentry.report(d)
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        partial = reentry.read(d, allow_incomplete=True)
    assert partial.num_rows == 90 - 25 and any("incomplete" in str(x.message) for x in w)
    with pytest.raises(reentry.CampaignError):
        reentry.read(tmp_path)  # not a campaign at all


def test_report_equals_report_json(cli_runs):
    for name in ("dispersed", "guided"):
        mine = reentry.report(cli_runs[name])
        theirs = cli_json("report", str(cli_runs[name]), "--json")
        for r in (mine, theirs):
            r.pop("elapsed_s", None)
        assert mine == theirs


def test_validate_gives_the_plan(specs):
    plan = reentry.validate(specs["dispersed"])
    assert plan["total_cases"] == 3 * 30 and plan["batches"] == 4
    assert plan["vehicles"] == ["sphere-cone-45", "sphere-cone-60", "truncated-sphere"]
    assert plan["factors"]["alpha_deg"]["min"] == -25.0
    printed = cli("validate", str(specs["dispersed"])).stdout
    assert f"spec hash   {plan['spec_hash']}" in printed
    guided = reentry.validate(specs["guided"])
    assert guided["laws"] == ["predictor-corrector", "terminal-point"]
    assert guided["total_cases"] == 8


# (file in tests/specs/bad, line, field, fragment of the message), as the corpus test has them.
BAD = [
    ("guidance-cycle-zero.toml", 16, "guidance.cycle_s", "must be between 0.1 s and 60 s, got 0"),
    ("guidance-law-typo.toml", 14, "guidance.law",
     'unknown value "predictor_corrector" (did you mean "predictor-corrector"?)'),
    ("guidance-no-target.toml", 13, "guidance.target", "guided cases need a target"),
]


@pytest.mark.parametrize("name,line,field,fragment", BAD)
def test_spec_errors_carry_their_position(name, line, field, fragment):
    path = REPO / "tests" / "specs" / "bad" / name
    with pytest.raises(reentry.SpecError) as e:
        reentry.validate(path)
    err = e.value
    assert isinstance(err, ValueError)
    assert err.path == str(path) and err.line == line and err.field == field
    assert fragment in err.reason and isinstance(err.column, int)
    # The message is the command line's, whole.
    printed = cli("validate", str(path), check=False)
    assert printed.returncode == 2 and str(err) in printed.stderr
    with pytest.raises(reentry.SpecError):
        reentry.run(path, progress=False)


def test_a_missing_spec_is_a_spec_error(tmp_path):
    with pytest.raises(reentry.SpecError) as e:
        reentry.validate(tmp_path / "nope.toml")
    assert e.value.line is None and "nope.toml" in str(e.value)


def test_stubs_list_every_option():
    stub = (Path(reentry.__file__).parent / "__init__.pyi").read_text()
    for key in reentry.OPTIONS:
        assert f"{key}:" in stub, key
    assert math.isfinite(reentry.fly("truncated-sphere", -20, -6.13)["heat_load_j_cm2"])
