"""Progress bars for long work: tqdm on a terminal, silent otherwise."""

from __future__ import annotations

import sys
from collections.abc import Iterable


def progress_bar(items: Iterable, desc: str = "", total: int | None = None,
                 enabled: bool = True):
    """Wrap ``items`` in a tqdm bar on stderr when it is a terminal and ``enabled``."""
    if not enabled or not sys.stderr.isatty():
        return items
    from tqdm import tqdm

    return tqdm(items, desc=desc, total=total, file=sys.stderr, leave=False)
