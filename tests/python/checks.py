"""A tally of named checks shared by the interop scripts: one line per check, then the
`N passed, M failed` line the test runners look for."""


class Checks:
    def __init__(self):
        self.passed = 0
        self.failed = 0

    def check(self, name, ok, detail=""):
        if ok:
            self.passed += 1
            print(f"ok    {name}")
        else:
            self.failed += 1
            print(f"FAIL  {name}" + (f": {detail}" if detail else ""))
        return ok

    def run(self, name, fn):
        """Runs fn() -> (ok, detail); an exception is a failure, not a crash."""
        try:
            ok, detail = fn()
        except Exception as e:  # noqa: BLE001 - report and go on with the other checks
            ok, detail = False, f"{type(e).__name__}: {e}"
        return self.check(name, ok, detail)

    def summary(self):
        print(f"{self.passed} passed, {self.failed} failed")
        return 1 if self.failed else 0
