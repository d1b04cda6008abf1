"""The safety filter's QP layer alone: a configuration with the backup check off.

Every configuration the library builds has the check on (what a controller uses). The tests of the
QP itself (its answer against quadprog, its rows, its bounds, its slack) need the answer the QP gives,
not the input the check then applies, so they turn the check off here, by name.
"""

from __future__ import annotations


def qp_only(config):
    """`config` with [safety.backup] off: the filter's answer is the QP's."""
    backup = config.backup
    backup.enabled = False
    config.backup = backup
    return config
