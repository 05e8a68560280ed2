"""One progress bar for every long loop (tqdm on stderr, off when asked or not a terminal)."""

from __future__ import annotations


class Progress:
    """A bar over ``total`` units; ``update(k)`` sets it to k, cheaply enough for a step loop."""

    def __init__(self, total: int, enabled: bool, label: str, unit: str = "step", every: int = 1):
        self.bar = None
        self.every = max(1, every)
        if enabled:
            from tqdm import tqdm  # noqa: PLC0415 - only when a bar is wanted

            self.bar = tqdm(total=total, unit=unit, desc=label, mininterval=0.5, leave=False)

    def update(self, k: int) -> None:
        if self.bar is not None and k % self.every == 0:
            self.bar.n = k
            self.bar.refresh()

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
            self.bar = None

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def iterate(iterable, enabled: bool, label: str, total: int | None = None, unit: str = "case"):
    """``iterable`` with a bar when ``enabled``."""
    if not enabled:
        return iterable
    from tqdm import tqdm  # noqa: PLC0415

    return tqdm(iterable, total=total, unit=unit, desc=label, leave=False)
