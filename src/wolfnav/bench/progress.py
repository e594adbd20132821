"""The progress bar of a sweep's episodes (and of the reruns for its path figures, and of
a COCO experiment's problems)."""

from __future__ import annotations

import sys
from typing import Any

from tqdm.auto import tqdm


def progress_bar(total: int, enabled: bool, desc: str, unit: str = "ep") -> Any:
    """A tqdm bar with ETA on stderr (disabled when not ``enabled`` or nothing to do)."""
    return tqdm(
        total=total,
        desc=desc,
        unit=unit,
        file=sys.stderr,
        disable=not enabled or total == 0,
        dynamic_ncols=True,
        smoothing=0.05,
    )


def note(message: str) -> None:
    """One line on stderr that does not tear a progress bar drawn there."""
    tqdm.write(message, file=sys.stderr)
