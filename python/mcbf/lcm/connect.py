"""Opening LCM: what a tool says when it cannot.

LCM's udpm provider needs a route for its multicast group; without one the Python binding raises
`RuntimeError: Couldn't create LCM` and lcm-logger only says "Couldn't initialize LCM!". Every tool
opens LCM here, so each answers a missing route (or any other failure to open) with one line that
says what to do.
"""

from __future__ import annotations

import os
import re
import socket

#: LCM's own default when neither --lcm-url nor $LCM_DEFAULT_URL is given.
LCM_DEFAULT = "udpm://239.255.76.67:7667?ttl=0"


def multicast_problem(lcm_url: str | None) -> str | None:
    """Why LCM cannot use this URL's multicast group here, or None. A UDP connect() sends nothing; it
    only asks the kernel for a route, which is what LCM's udpm provider needs (without one lcm-logger
    only says "Couldn't initialize LCM!")."""
    url = lcm_url or os.environ.get("LCM_DEFAULT_URL") or LCM_DEFAULT
    m = re.match(r"^udpm://([0-9.]+)(?::(\d+))?", url)
    if not m:
        return None  # memq://, file://, a provider we do not know: LCM reports its own errors
    group, port = m[1], int(m[2] or 7667)
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as sock:
        try:
            sock.connect((group, port))
        except OSError as e:
            return (
                f"the LCM URL {url} needs a route for its multicast group {group}, and this machine has none "
                f"({e.strerror}). Add one on loopback, so that the traffic stays on this host (as root): "
                f"`ip link set lo multicast on && ip route add 239.0.0.0/8 dev lo`; or give --lcm-url / "
                f"$LCM_DEFAULT_URL a group on an interface that has a multicast route"
            )
    return None


def open_lcm(url: str | None = None):
    """An lcm.LCM on `url` (None: $LCM_DEFAULT_URL or LCM's default). Raises ValueError with the reason
    and the remedy when it cannot be opened (the CLI prints it as one line)."""
    import lcm

    problem = multicast_problem(url)
    if problem:
        raise ValueError(problem)
    try:
        return lcm.LCM(url) if url else lcm.LCM()
    except RuntimeError as e:
        raise ValueError(f"cannot open LCM ({url or os.environ.get('LCM_DEFAULT_URL') or LCM_DEFAULT}): {e}") from None
