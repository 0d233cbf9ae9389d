#!/usr/bin/env python3
"""Regenerates, or checks, every pasted command output of README.md and docs/*.md.

    cargo build --release && python3 scripts/readme-outputs.py [--check] [--binary PATH] [FILE...]

A block to regenerate is marked in a page by an HTML comment naming the command, followed by a
```text fence:

    <!-- output: reentry case --vehicle truncated-sphere --alpha-deg -3.52 --gamma-deg -6.13 -->
    ```text
    $ reentry case ...
    (output)
    ```

The blocks of one page run in order in one fresh scratch directory that sees the repository's
`campaigns/`, `tests/` and `docs/` (so `outputs/` starts empty, a later block may read what an
earlier one wrote, and the user's own outputs are never touched), with `reentry` being the
binary (`target/release/reentry` unless --binary). A block shows `$ COMMAND`, then what the
command printed, stderr and stdout in the order written. A line `...` in a block stands for
the lines it leaves out: the lines before it are the output's first ones, those after it its
last ones, and a regenerated block keeps that shape.

`<!-- run: COMMAND -->` runs a shell command in the page's scratch directory (with `reentry`
on the PATH) and shows nothing: the setup a later block needs (a damaged file, a bad spec).

--check changes nothing and exits 1 naming every stale block: a block is current when it equals
the command's output line for line, except what differs from run to run and machine to machine
(wall times, rates, ETAs, thread counts), which is masked on both sides.
"""

import glob
import os
import re
import shutil
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
MARK = re.compile(
    r"^<!-- (?:output: (?P<cmd>.+?) -->\n```text\n(?P<body>.*?)```\n|run: (?P<setup>.+?) -->\n)",
    re.S | re.M,
)

# What changes between two runs of the same binary on the same inputs.
VOLATILE = [
    (re.compile(r"\b\d+(\.\d+)?\s?(ms|µs|us|ns|s)\b"), "<time>"),
    (re.compile(r"\b\d+m\d+(\.\d+)?s\b"), "<time>"),
    (re.compile(r"\b\d+(\.\d+)?h\d*m?\b"), "<time>"),
    (re.compile(r"\b\d+ cases/s\b"), "<rate>"),
    (re.compile(r"\bon \d+ threads?\b"), "on <n> threads"),
    (re.compile(r"ETA [^,\s]+"), "ETA <eta>"),
]


def mask(text):
    for pattern, repl in VOLATILE:
        text = pattern.sub(repl, text)
    return text


def run(binary, cmd, cwd):
    argv = cmd.split()
    assert argv[0] == "reentry", cmd
    # A trailing `2>/dev/null` shows stdout alone (the summary without the progress log).
    quiet = argv[-1] == "2>/dev/null"
    if quiet:
        argv = argv[:-1]
    p = subprocess.run(
        [binary] + argv[1:],
        cwd=cwd,
        stdout=subprocess.PIPE,
        stderr=subprocess.DEVNULL if quiet else subprocess.STDOUT,
        text=True,
        env={**os.environ, "NO_COLOR": "1"},
    )
    return f"$ {cmd}\n{p.stdout}"


def setup(binary, cmd, cwd):
    bindir = os.path.join(cwd, ".bin")
    if not os.path.exists(bindir):
        os.mkdir(bindir)
        os.symlink(binary, os.path.join(bindir, "reentry"))
    env = {**os.environ, "NO_COLOR": "1", "PATH": bindir + os.pathsep + os.environ["PATH"]}
    p = subprocess.run(cmd, shell=True, cwd=cwd, env=env, capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(f"setup command failed ({p.returncode}): {cmd}\n{p.stdout}{p.stderr}")


def shaped(old, new):
    """`new` in the shape of `old`: cut where `old` has a `...` line."""
    o = old.splitlines()
    if "..." not in o:
        return new
    k = o.index("...")
    m = len(o) - k - 1
    n = new.splitlines()
    if len(n) <= k + m:
        return new
    return "\n".join(n[:k] + ["..."] + (n[len(n) - m :] if m else [])) + "\n"


def pages(args):
    if args:
        return [os.path.abspath(a) for a in args]
    return [os.path.join(ROOT, "README.md")] + sorted(glob.glob(os.path.join(ROOT, "docs", "*.md")))


def main():
    argv = sys.argv[1:]
    check = "--check" in argv
    binary = os.path.join(ROOT, "target", "release", "reentry")
    files = []
    i = 0
    while i < len(argv):
        a = argv[i]
        if a == "--check":
            pass
        elif a == "--binary":
            i += 1
            if i == len(argv):
                sys.exit("--binary needs a path")
            binary = os.path.abspath(argv[i])
        elif a.startswith("-"):
            sys.exit(f"unknown option {a}")
        else:
            files.append(a)
        i += 1
    if not os.path.exists(binary):
        sys.exit(f"{binary} is missing: cargo build --release first (or pass --binary)")
    stale, blocks = [], 0
    for page in pages(files):
        text = open(page, encoding="utf-8").read()
        if not MARK.search(text):
            continue
        scratch = tempfile.mkdtemp(prefix="reentry-docs-")
        for d in ["campaigns", "tests", "docs"]:
            os.symlink(os.path.join(ROOT, d), os.path.join(scratch, d))
        name = os.path.relpath(page, ROOT)

        def replace(m):
            nonlocal blocks
            if m.group("setup"):
                setup(binary, m.group("setup"), scratch)
                return m.group(0)
            blocks += 1
            new = shaped(m.group("body"), run(binary, m.group("cmd"), scratch))
            if mask(m.group("body")) != mask(new):
                stale.append((name, m.group("cmd"), m.group("body"), new))
            return f"<!-- output: {m.group('cmd')} -->\n```text\n{new}```\n"

        out = MARK.sub(replace, text)
        shutil.rmtree(scratch)
        if not check and out != text:
            open(page, "w", encoding="utf-8").write(out)
    if check:
        for name, cmd, old, new in stale:
            print(f"stale: {name}: {cmd}")
            for a, b in zip(mask(old).splitlines(), mask(new).splitlines()):
                if a != b:
                    print(f"    pasted: {a}\n    now:    {b}")
                    break
            else:
                print(f"    {len(old.splitlines())} lines pasted, {len(new.splitlines())} now")
        print(f"{blocks} blocks checked, {len(stale)} stale")
        sys.exit(1 if stale else 0)
    print(f"{blocks} blocks regenerated")


if __name__ == "__main__":
    main()
