"""The one progress bar: tqdm on stderr, or a silent stand-in.

Shared by render, study and optimize (a private helper outside the layers, like
``_io``), so the rules below are written once.
"""

from __future__ import annotations

import sys

__all__ = ["progress_bar"]


class _NoBar:
    def update(self, n: int = 1) -> None:
        pass

    def set_postfix_str(self, text: str, refresh: bool = True) -> None:
        pass

    def close(self) -> None:
        pass


def progress_bar(total: int, enabled: bool | None, *, desc: str, unit: str, leave: bool = True):
    """A tqdm bar on stderr, or a stand-in with the same methods that shows nothing.

    ``enabled`` None shows the bar only when stderr is a terminal. Make the bar
    *after* starting a fork pool: tqdm starts a monitor thread, and a process
    with threads must not fork.
    """
    if enabled is None:
        enabled = bool(getattr(sys.stderr, "isatty", lambda: False)())
    # tqdm(disable=True) still starts its monitor thread and never stops it, and
    # a thread in this process rules out fork for the next pool: no tqdm at all then.
    if not enabled:
        return _NoBar()
    from tqdm import tqdm

    return tqdm(total=total, file=sys.stderr, unit=unit, desc=desc, leave=leave, dynamic_ncols=True)
