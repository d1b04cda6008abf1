"""Progress bars (tqdm) for anything that takes longer than a second; silent when not on a terminal."""

from __future__ import annotations

import sys
from collections.abc import Callable, Iterable, Iterator
from typing import TypeVar

T = TypeVar("T")


def progress(
    items: Iterable[T],
    desc: str,
    disable: bool = False,
    label: Callable[[T], str] | None = None,
    total: int | None = None,
) -> Iterator[T]:
    """Iterates `items` with a tqdm bar on stderr. `label(item)` shows which item is running."""
    try:
        from tqdm import tqdm
    except ImportError:  # tqdm is a dependency; stay usable without it
        yield from items
        return
    bar = tqdm(items, desc=desc, disable=disable or not sys.stderr.isatty(), total=total, leave=False, file=sys.stderr)
    for item in bar:
        if label is not None:
            bar.set_postfix_str(label(item))
        yield item
