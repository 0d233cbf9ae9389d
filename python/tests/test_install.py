"""The first hour: the built wheel installed into a fresh venv the way a user installs it
(its declared dependencies from PyPI), the README's Python snippet run as written, the
worked example with the `examples` extra, and the extension module shipped stripped.

Needs REENTRY_WHEEL, the wheel to install (scripts/python-test.sh sets it), and PyPI."""

from __future__ import annotations

import os
import re
import shutil
import struct
import subprocess
import sys
from pathlib import Path

import pytest

from conftest import REPO

WHEEL = os.environ.get("REENTRY_WHEEL")

# The installed extension module's bound: stripped, the module (the engine, Arrow, Parquet,
# zstd) is 12.5 MB in the release profile and 12.6 MB in the ci one, so twice that leaves
# the engine room to grow, while the release profile's debug info (119.5 MB) cannot pass.
# Symbols alone (3 MB) could; the section check below is what catches them.
MAX_EXTENSION_BYTES = 25_000_000


def readme_snippet() -> str:
    """The README's Python snippet under "A third command", as written."""
    text = (REPO / "README.md").read_text()
    after = text[text.index("A third command"):]
    return re.search(r"```python\n(.*?)```", after, re.S).group(1)


def elf_sections(path: Path) -> list:
    """The section names of a 64-bit little-endian ELF file."""
    data = path.read_bytes()
    assert data[:4] == b"\x7fELF" and data[4] == 2 and data[5] == 1, "not a 64-bit LE ELF"
    shoff, = struct.unpack_from("<Q", data, 0x28)
    shentsize, shnum, shstrndx = struct.unpack_from("<HHH", data, 0x3A)
    def header(i):
        return struct.unpack_from("<IIQQQQ", data, shoff + i * shentsize)
    names_at = header(shstrndx)[4]
    names = []
    for i in range(shnum):
        start = names_at + header(i)[0]
        names.append(data[start:data.index(b"\0", start)].decode())
    return names


def run(args, **kw) -> subprocess.CompletedProcess:
    p = subprocess.run([str(a) for a in args], capture_output=True, text=True, **kw)
    assert p.returncode == 0, f"{args}: {p.stderr[-3000:]}"
    return p


@pytest.mark.skipif(not WHEEL, reason="REENTRY_WHEEL (the wheel to install) is not set")
def test_a_fresh_venv_runs_the_readme_and_the_worked_example(tmp_path):
    venv = tmp_path / "venv"
    run([sys.executable, "-m", "venv", venv])
    py = venv / "bin" / "python"
    pip = [py, "-m", "pip", "install", "--quiet", "--disable-pip-version-check"]
    run([*pip, WHEEL], timeout=1200)
    # From a directory holding the repository's campaigns/, as the README's run is.
    work = tmp_path / "work"
    shutil.copytree(REPO / "campaigns", work / "campaigns")
    run([py, "-c", readme_snippet()], cwd=work, timeout=600)
    assert (work / "outputs" / "paper-figs-8-10" / "campaign.json").is_file()

    module = Path(run([py, "-c", "import reentry._reentry as m; print(m.__file__)"])
                  .stdout.strip())
    assert module.stat().st_size < MAX_EXTENSION_BYTES, module.stat().st_size
    if sys.platform.startswith("linux"):
        sections = elf_sections(module)
        assert ".text" in sections
        assert not [s for s in sections if s == ".symtab" or s.startswith(".debug")], sections

    run([*pip, f"{WHEEL}[examples]"], timeout=1200)
    printed = run([py, REPO / "python" / "examples" / "notebook.py"], cwd=work, timeout=600)
    assert "G_max = 9 g at gamma" in printed.stdout
