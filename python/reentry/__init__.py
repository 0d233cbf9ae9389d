"""reentry: batch Monte Carlo of atmospheric entry for a lunar-return capsule, from Python.

The engine is the Rust crate of the same name; this package calls it in-process (no
subprocess, no copy of the physics). Units are SI inside; the edges speak degrees, km,
m/s, kg, W/cm² and J/cm², and every column and field carries its unit in its name.

- ``fly(vehicle, alpha_deg, gamma_deg, **options)``: one case, the fields of
  ``reentry case --json``.
- ``fly_many(cases, **options)``: many cases in parallel, a ``pyarrow.Table`` with the
  campaign ``cases`` table's schema.
- ``validate(spec)``, ``run(spec)``, ``read(directory)``, ``report(directory)``: campaigns,
  as ``reentry validate``, ``run``, and the verifying store and ``report --json``.

Errors: ``SpecError`` (a ValueError, with ``path``, ``line``, ``column``, ``field``) for a
spec, ``OptionError`` (a ValueError, with ``option`` and ``row``) for an option,
``CampaignError`` (with ``directory`` and ``exit_code``) for a campaign directory.
"""

from __future__ import annotations

import json
import os
import sys
import time
import warnings
from typing import Any, Dict, Mapping, Optional, Union

from . import _reentry
from .errors import CampaignError, OptionError, SpecError

__version__: str = _reentry.__version__
OPTIONS: tuple = tuple(_reentry.OPTION_KEYS)
"""Every keyword of ``fly`` (and, per row or for all rows, of ``fly_many``)."""

__all__ = [
    "fly",
    "fly_many",
    "validate",
    "run",
    "read",
    "report",
    "SpecError",
    "OptionError",
    "CampaignError",
    "OPTIONS",
]

PathLike = Union[str, "os.PathLike[str]"]


def fly(
    vehicle: str,
    alpha_deg: float,
    gamma_deg: float,
    trajectory: bool = False,
    trajectory_interval_s: Optional[float] = None,
    **options: Any,
) -> Dict[str, Any]:
    """Fly one entry case and return its results: the same fields and values as
    ``reentry case --json`` with the same options.

    Args:
        vehicle: ``sphere-cone-45``, ``sphere-cone-60``, ``truncated-sphere`` or ``custom``
            (with ``cd``, ``cl``, ``area_m2``, ``nose_radius_m``).
        alpha_deg: angle of attack, deg (negative gives lift up for these blunt bodies).
        gamma_deg: flight-path angle at the entry interface, deg (negative below the horizon).
        **options: any flag of ``reentry case`` as a keyword, ``--velocity-m-s`` as
            ``velocity_m_s`` (m/s), ``altitude_m`` (m), ``heading_deg`` (deg north from east),
            ``latitude_deg``, ``longitude_deg`` (deg), ``mass_kg`` (kg), ``bank_deg`` (deg),
            ``integrator`` (``"adaptive"`` or ``"rk4"``), ``dt_s`` (s), ``rtol``,
            ``full_descent``, ``no_rotation`` (bool), ``heating_k`` (SI), ``radiative``,
            ``guidance`` (``"none"``, ``"predictor-corrector"``, ``"apollo"``,
            ``"terminal-point"``),
            ``target_downrange_km``, ``target_crossrange_km`` (km), ``target_latitude_deg``,
            ``target_longitude_deg`` (deg), the guidance settings of a spec's ``[guidance]``
            (``cycle_s`` (s), ``activation_g`` (g),
            ``final_bank_deg`` (deg), ``end_speed_m_s`` (m/s), ``predictor_step_s`` (s),
            ``max_predictions``, ``deadband_high_deg``, ``deadband_low_deg`` (deg),
            ``estimator_gain``, ``g_limiter_fraction``, ``bank_rate_deg_s`` (deg/s),
            ``bank_accel_deg_s2`` (deg/s²), ``min_bank_deg`` (deg), ``heat_rate_limit_w_cm2``
            (W/cm²), ``q_limit_pa`` (Pa)), ``g_limit`` (g), ``cd``, ``cl``, ``area_m2`` (m²), ``nose_radius_m`` (m),
            ``repeat`` (fly this many times and add the median wall time per trajectory;
            Ctrl-C stops the repeats);
            and the dispersions a campaign draws: ``density_scale`` (factor),
            ``d_mass_pct``, ``d_cd_pct``, ``d_cl_pct``, ``d_parachute_cd_pct`` (%),
            ``d_gamma_deg`` (deg), ``d_velocity_m_s`` (m/s), ``d_heading_deg`` (deg),
            ``density_perturbation`` (76 ln-density values at 0, 2, ..., 150 km).
        trajectory: also return the case's time history, as ``reentry case --trajectory``
            writes it (not with ``repeat``).
        trajectory_interval_s: the spacing of its samples in flight time, s (default 1; 0.01 to 1e6).

    Returns:
        A dict: ``status``, ``g_max_entry`` (g), ``heat_load_j_cm2`` (J/cm²),
        ``tps_fraction_pct`` (%), ``splash_latitude_deg``, ``downrange_km``, ... (the README's
        ``reentry case`` fields), and for a guided case ``guidance_law``, ``miss_km``, ...
        With ``trajectory=True``, ``result["trajectory"]`` is a ``pyarrow.Table`` with the
        columns of a campaign's trajectories table (``time_s``, ``altitude_m``,
        ``velocity_m_s``, ``gamma_deg``, ``latitude_deg``, ``longitude_deg``, ``bank_deg``,
        ``load_factor_g``, ``heat_rate_w_cm2``, ``dynamic_pressure_pa``, ...): a sample every
        ``trajectory_interval_s``, the canopy deploys and the splashdown.

    Raises:
        OptionError: an option out of range or that does not apply (the message names it).
        TypeError: an unknown keyword or a value of the wrong type.
        KeyboardInterrupt: Ctrl-C during ``repeat`` flights (answered within tenths of a
            second).
    """
    options = _renamed(options, "fly()")
    text, history = _reentry.fly(
        vehicle,
        alpha_deg,
        gamma_deg,
        trajectory=trajectory,
        trajectory_interval_s=trajectory_interval_s,
        **options,
    )
    result = json.loads(text)
    if history is not None:
        import pyarrow as pa

        result["trajectory"] = pa.ipc.open_stream(history).read_all()
    return result


def _renamed(options: Dict[str, Any], where: str) -> Dict[str, Any]:
    """The options with each renamed one (the extension's RENAMED, old to new) under its new
    name, and a DeprecationWarning that names it."""
    for old, new in _reentry.RENAMED:
        if old in options:
            if new in options:
                raise TypeError(f"{where}: `{old}` is the old name of `{new}`; give one of them")
            warnings.warn(
                f"{where}: `{old}` is now `{new}`; the old name still works",
                DeprecationWarning,
                stacklevel=3,
            )
            options[new] = options.pop(old)
    return options


def _as_table(cases: Any):
    import pyarrow as pa

    if isinstance(cases, pa.Table):
        return cases
    if isinstance(cases, pa.RecordBatch):
        return pa.Table.from_batches([cases])
    module = type(cases).__module__
    if module.startswith("pandas"):
        # pandas' missing values (NaN, None, NaT) become nulls: "not given" for that row.
        return pa.Table.from_pandas(cases, preserve_index=False)
    if hasattr(cases, "to_arrow") and callable(cases.to_arrow):  # polars and friends
        table = cases.to_arrow()
        if isinstance(table, pa.Table):
            return table
    if isinstance(cases, Mapping):
        columns = {}
        for name, values in cases.items():
            if isinstance(values, (str, bytes, int, float, bool)) or values is None:
                raise TypeError(
                    f"fly_many(): column `{name}` is a single value; give a value that is "
                    f"the same for every row as a keyword: fly_many(cases, {name}=...)"
                )
            if isinstance(values, (pa.Array, pa.ChunkedArray)):
                columns[str(name)] = values
                continue
            try:
                columns[str(name)] = pa.array(values)
            except (pa.ArrowInvalid, pa.ArrowTypeError) as e:
                raise TypeError(_mixed_column(str(name), values, e)) from None
        return pa.table(columns)
    raise TypeError(
        "fly_many(): cases must be a pandas DataFrame, a pyarrow Table or RecordBatch, or a "
        f"dict of columns, not {type(cases).__name__}"
    )


def _mixed_column(name: str, values: Any, error: Exception) -> str:
    """What is wrong with a column pyarrow cannot convert: the first row whose value is not
    of the kind of the column's first value (a NaN among names, a name among numbers)."""
    import numbers

    def kind(v: Any) -> str:
        if isinstance(v, (str, bytes)):
            return "a string"
        if isinstance(v, (bool, numbers.Number)):
            return "a number"
        return type(v).__name__

    items = list(values)
    given = [(i, v) for i, v in enumerate(items) if v is not None]
    if given:
        want = kind(given[0][1])
        for i, v in given:
            if kind(v) != want:
                shown = "NaN" if isinstance(v, float) and v != v else repr(v)
                return (
                    f"fly_many(): column `{name}`, row {i}: {shown} where the column's first "
                    f"value is {want}; every row needs {want}, or None (not given: the "
                    "keyword's value)"
                )
    return f"fly_many(): column `{name}`: {error}"


def _columns(table) -> Dict[str, tuple]:
    """The table's columns as the extension module takes them: bytes, no per-value objects
    (strings as a dictionary and its indices), so that 10⁶ rows cross in milliseconds."""
    import numpy as np
    import pyarrow as pa
    import pyarrow.compute as pc

    nodes = _reentry.DENSITY_PROFILE_NODES
    out: Dict[str, tuple] = {}
    for name in table.column_names:
        col = table.column(name)
        if pa.types.is_dictionary(col.type):
            col = pc.cast(col, col.type.value_type)
        t = col.type
        arr = col.combine_chunks() if col.num_chunks != 1 else col.chunk(0)

        def mask(a):
            if a.null_count == 0:
                return None
            return a.is_valid().to_numpy(zero_copy_only=False).astype(np.uint8).tobytes()

        if pa.types.is_string(t) or pa.types.is_large_string(t):
            coded = pc.dictionary_encode(arr)
            indices = coded.indices.fill_null(0).to_numpy(zero_copy_only=False)
            out[name] = (
                "str",
                np.ascontiguousarray(indices, dtype="<u4").tobytes(),
                mask(arr),
                coded.dictionary.to_pylist(),
            )
        elif pa.types.is_boolean(t):
            values = arr.fill_null(False).to_numpy(zero_copy_only=False)
            out[name] = ("bool", np.ascontiguousarray(values, dtype=np.uint8).tobytes(), mask(arr))
        elif pa.types.is_list(t) or pa.types.is_large_list(t) or pa.types.is_fixed_size_list(t):
            if arr.null_count:
                raise ValueError(
                    f"fly_many(): column `{name}` has null rows; give every row {nodes} "
                    "values, or leave the column out"
                )
            lengths = pc.list_value_length(arr).to_numpy(zero_copy_only=False)
            bad = np.nonzero(lengths != nodes)[0]
            if len(bad):
                raise ValueError(
                    f"fly_many(): column `{name}`, row {int(bad[0])}: expected {nodes} values "
                    f"(ln-density at 0, 2, ..., 150 km), got {int(lengths[bad[0]])}"
                )
            values = pc.cast(arr.flatten(), pa.float32()).to_numpy(zero_copy_only=False)
            out[name] = ("profile", np.ascontiguousarray(values, dtype="<f4").tobytes(), None)
        elif pa.types.is_integer(t) or pa.types.is_floating(t) or pa.types.is_decimal(t):
            values = pc.cast(arr, pa.float64()).fill_null(0.0).to_numpy(zero_copy_only=False)
            out[name] = (
                "f64",
                np.ascontiguousarray(values, dtype="<f8").tobytes(),
                mask(arr),
            )
        elif pa.types.is_null(t):  # all null (e.g. an empty list): not given in any row
            out[name] = ("f64", bytes(8 * len(arr)), bytes(len(arr)))
        else:
            raise TypeError(
                f"fly_many(): column `{name}` has type {t}; expected numbers, strings, bools "
                "or (density_perturbation) lists of numbers"
            )
    return out


def fly_many(cases: Any, *, threads: Optional[int] = None, **options: Any):
    """Fly many cases in parallel (on all cores, the GIL released) and return their rows.

    Args:
        cases: a pandas DataFrame, a pyarrow Table or RecordBatch, or a dict of equally long
            columns (lists, numpy arrays, pyarrow arrays). Each column is an option of
            ``fly`` for that row (``alpha_deg``, ``gamma_deg``, ``vehicle``, ``mass_kg``,
            ``target_downrange_km``, the dispersions ``density_scale``, ``d_mass_pct``, ...,
            ``density_perturbation``), or ``case_id`` / ``design_index`` (kept in the rows;
            default: the row number). A null (pandas: NaN) means "not given" for that row;
            a NaN in a numpy or pyarrow column is a value, refused by name and row. An
            unknown column is refused, so a misspelt name never goes unnoticed.
        threads: worker threads (default: all cores).
        **options: options for every row that a column does not give, as for ``fly``.

    Returns:
        A ``pyarrow.Table`` with the schema of a campaign's ``cases`` table (README, "Output
        columns"), one row per input row, in order. It is held in memory (at most 563 bytes
        a row, 867 with ``density_perturbation``); a campaign (``run``) writes its rows to
        disk instead.

    Raises:
        OptionError: a row's option is out of range (``.row`` says which).
        TypeError, ValueError: an unknown column or keyword, a column of the wrong type.
        MemoryError: the table would not fit in what this process can allocate (refused
            before anything flies; the message gives the sizes).
        KeyboardInterrupt: Ctrl-C (answered within tenths of a second, also while
            terminal-point references are built).
    """
    import pyarrow as pa
    import pyarrow.ipc  # noqa: F401

    table = _as_table(cases)
    renamed = _renamed({n: n for n in table.column_names}, "fly_many()")
    new_name = {old: new for new, old in renamed.items()}
    table = table.rename_columns([new_name[n] for n in table.column_names])
    options = _renamed(options, "fly_many()")

    def decode(part: bytes):
        # An Arrow IPC stream: the table's buffers are the bytes' (no copy).
        return pa.ipc.open_stream(part).read_all()

    # Each slice of rows is handed over as soon as it is flown, so the rows are held once,
    # as the table returned.
    return pa.concat_tables(
        _reentry.fly_many(table.num_rows, _columns(table), options, decode, threads)
    )


def validate(spec: PathLike) -> Dict[str, Any]:
    """Check a campaign spec (TOML) and return its plan: name, spec hash, design, vehicles,
    laws, cases per vehicle and in total, batches, factor ranges, dispersions, settings.

    Raises:
        SpecError: the spec does not validate (``path``, ``line``, ``column``, ``field``).
    """
    return json.loads(_reentry.validate(os.fspath(spec)))


class _Progress:
    """A progress bar for ``run``: tqdm's (notebook-aware) when tqdm is installed, else a
    line on stderr rewritten at most twice a second."""

    def __init__(self) -> None:
        self._bar = None
        self._last = 0.0
        self._line = False
        try:
            from tqdm.auto import tqdm  # noqa: F401

            self._tqdm = tqdm
        except ImportError:
            self._tqdm = None

    def __call__(self, done: int, total: int, failed: int) -> None:
        if total == 0:
            return
        if self._tqdm is not None:
            if self._bar is None:
                self._bar = self._tqdm(total=total, unit="cases", desc="reentry run")
            self._bar.n = done
            self._bar.set_postfix(failed=failed, refresh=False)
            self._bar.refresh()
            return
        now = time.monotonic()
        if now - self._last < 0.5 and done < total:
            return
        self._last = now
        sys.stderr.write(
            f"\rreentry run: {done}/{total} cases ({100.0 * done / total:.1f} %), failed {failed}"
        )
        sys.stderr.flush()
        self._line = True

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()
        elif self._line:
            sys.stderr.write("\n")


def run(
    spec: PathLike,
    output: Optional[PathLike] = None,
    threads: Optional[int] = None,
    progress: bool = True,
    fresh: bool = False,
) -> str:
    """Run (or resume) a campaign, as ``reentry run SPEC --output OUTPUT``, and return its
    output directory.

    The run checkpoints every batch: after a crash or Ctrl-C, calling ``run`` again resumes
    where it stopped (damaged or foreign files are detected, set aside and redone).

    Args:
        spec: the campaign spec (TOML).
        output: output directory (default: ``outputs/NAME`` under the current directory);
            an empty or blank path is refused before anything is written.
        threads: worker threads (default: all cores).
        progress: show a progress bar (tqdm's in notebooks and terminals when installed).
        fresh: discard what the output directory holds and start over.

    Raises:
        SpecError: the spec does not validate.
        ValueError: ``output`` is empty, blank or holds a NUL.
        CampaignError: the directory is locked by another run, or holds another campaign.
        KeyboardInterrupt: Ctrl-C (answered within tenths of a second, also while
            terminal-point references are built); every batch written is kept, a batch in flight is not
            written, and calling ``run`` again resumes.

    Warns:
        RuntimeWarning: some cases ended ``failed`` (each has its row and message).
    """
    bar = _Progress() if progress else None
    try:
        summary = json.loads(
            _reentry.run(
                os.fspath(spec),
                output=None if output is None else os.fspath(output),
                threads=threads,
                fresh=fresh,
                progress=bar,
            )
        )
    finally:
        if bar is not None:
            bar.close()
    if summary["failed"]:
        warnings.warn(
            f"{summary['failed']} of {summary['cases']} cases ended `failed` (see their "
            "`message` column)",
            RuntimeWarning,
            stacklevel=2,
        )
    return summary["output"]


def read(directory: PathLike, allow_incomplete: bool = False):
    """The ``cases`` table of a campaign directory as a ``pyarrow.Table``, read through the
    verifying store: every part file is checked against its journalled digest first.

    Args:
        directory: the campaign output directory.
        allow_incomplete: read the verified parts of an incomplete campaign (with a warning
            saying what is missing) instead of refusing it.

    Raises:
        CampaignError: the directory is incomplete, damaged or not a campaign
            (``exit_code`` 2), or cannot be read.
    """
    import pyarrow as pa
    import pyarrow.parquet as pq

    parts, missing = _reentry.verified_parts(os.fspath(directory), allow_incomplete)
    if missing is not None:
        warnings.warn(
            f"{os.fspath(directory)} is incomplete ({missing}); only its verified parts are read",
            RuntimeWarning,
            stacklevel=2,
        )
    # One thread per file, as in fly_many (pyarrow 26's exit-time abort).
    return pa.concat_tables([pq.read_table(p, use_threads=False) for p in parts])


def report(directory: PathLike, allow_incomplete: bool = False) -> Dict[str, Any]:
    """The summary of ``reentry report DIR --json``: per vehicle (and per target and law for
    guided campaigns) the status counts, G_max, heat load, TPS fraction and miss statistics.

    Raises:
        CampaignError: as ``read``.
    """
    return json.loads(_reentry.report(os.fspath(directory), allow_incomplete))
