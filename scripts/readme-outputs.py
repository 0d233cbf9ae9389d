#!/usr/bin/env python3
"""Regenerates every pasted command output of README.md from the current binary.

    cargo build --release && python3 scripts/readme-outputs.py [--check]

A block to regenerate is marked in the README by an HTML comment naming the command, followed by
a ```text fence:

    <!-- output: reentry case --vehicle truncated-sphere --alpha-deg -3.52 --gamma-deg -6.13 -->
    ```text
    $ reentry case ...
    (output)
    ```

The commands run in a fresh scratch directory that sees the repository's `campaigns/` and
`tests/` (so `outputs/` starts empty and the user's own outputs are never touched), with
`reentry` being `target/release/reentry`. A block shows `$ COMMAND`, then what the command
printed, stderr and stdout in the order written. `--check` changes nothing and exits 1 if a
block's first line or its shape (line count) is stale; wall times and rates always differ.
"""

import os
import re
import shutil
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BIN = os.path.join(ROOT, "target", "release", "reentry")
MARK = re.compile(r"^<!-- output: (?P<cmd>.+?) -->\n```text\n(?P<body>.*?)```\n", re.S | re.M)


def run(cmd, cwd):
    argv = cmd.split()
    assert argv[0] == "reentry", cmd
    p = subprocess.run(
        [BIN] + argv[1:],
        cwd=cwd,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,
        text=True,
        env={**os.environ, "NO_COLOR": "1"},
    )
    return f"$ {cmd}\n{p.stdout}"


def main():
    check = "--check" in sys.argv
    if not os.path.exists(BIN):
        sys.exit(f"{BIN} is missing: cargo build --release first")
    readme = os.path.join(ROOT, "README.md")
    text = open(readme, encoding="utf-8").read()
    scratch = tempfile.mkdtemp(prefix="reentry-readme-")
    for d in ["campaigns", "tests"]:
        os.symlink(os.path.join(ROOT, d), os.path.join(scratch, d))
    stale = []

    def replace(m):
        new = run(m.group("cmd"), scratch)
        old = m.group("body")
        if old.splitlines()[:1] != new.splitlines()[:1] or len(old.splitlines()) != len(
            new.splitlines()
        ):
            stale.append(m.group("cmd"))
        return f"<!-- output: {m.group('cmd')} -->\n```text\n{new}```\n"

    out = MARK.sub(replace, text)
    shutil.rmtree(scratch)
    if check:
        for c in stale:
            print(f"stale: {c}")
        sys.exit(1 if stale else 0)
    if out != text:
        open(readme, "w", encoding="utf-8").write(out)
    print(f"{len(MARK.findall(text))} blocks regenerated")


if __name__ == "__main__":
    main()
