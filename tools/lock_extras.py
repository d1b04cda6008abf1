"""Packages installed in this interpreter's environment that tools/requirements.lock does not list.

    python tools/lock_extras.py LOCK [--remove]

Prints them (one line); with --remove, uninstalls them (tools/install-deps), so that an environment
an earlier, unpinned install filled holds exactly the lock. mcbf itself is never counted.
"""

import re
import subprocess
import sys


def canonical(name: str) -> str:
    return re.sub(r"[-_.]+", "-", name).lower()


def main(argv: list[str]) -> int:
    lock, remove = argv[0], "--remove" in argv[1:]
    with open(lock) as f:
        locked = {canonical(m[1]) for m in (re.match(r"^([A-Za-z0-9_.-]+)==", line) for line in f) if m}
    frozen = subprocess.run(
        [sys.executable, "-m", "pip", "freeze", "--all"], capture_output=True, text=True, check=True
    ).stdout.splitlines()
    installed = {canonical(re.split(r"==| @ ", line)[0]) for line in frozen if line and not line.startswith("#")}
    extra = sorted(installed - locked - {"mcbf"})
    if extra:
        print(f"install-deps: not in {lock}: {' '.join(extra)}" + ("; removing them" if remove else ""))
        if remove:
            subprocess.run([sys.executable, "-m", "pip", "uninstall", "-q", "-y", *extra], check=True)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
