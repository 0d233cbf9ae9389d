"""Describe the machine and the tool versions of a bench-peers run, as one JSON object.

Usage: machine.py LOAD_BEFORE LOAD_AFTER RUSTC_VERSION > machine.json
"""

import json
import os
import platform
import subprocess
import sys
from importlib import metadata


def cpu_model():
    try:
        out = subprocess.run(["lscpu"], capture_output=True, text=True).stdout
        for line in out.splitlines():
            if line.startswith("Model name:"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


def blas():
    import scipy.integrate  # noqa: F401  (loads scipy's own OpenBLAS too)
    import scipy.interpolate  # noqa: F401
    from threadpoolctl import threadpool_info

    return sorted({f"{i.get('internal_api')} {i.get('version')} ({i.get('architecture')})" for i in threadpool_info()})


def main():
    load_before, load_after, rustc = sys.argv[1], sys.argv[2], sys.argv[3]
    versions = {
        "Python": platform.python_version(),
        "numpy": metadata.version("numpy"),
        "scipy": metadata.version("scipy"),
        "AMAT": metadata.version("amat"),
        "fluids": metadata.version("fluids"),
        "BLAS": ", ".join(blas()),
        "rustc": rustc.removeprefix("rustc ").split(" (")[0],
    }
    summary = (
        f"{platform.machine()}, {os.cpu_count()} cores ({cpu_model()}), "
        f"{platform.system()} {platform.release()}; load average {load_before} before, {load_after} after"
    )
    json.dump({"summary": summary, "versions": ", ".join(f"{k} {v}" for k, v in versions.items())}, sys.stdout)


if __name__ == "__main__":
    main()
