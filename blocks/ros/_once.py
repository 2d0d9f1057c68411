"""Log each distinct run-time problem of a component once, so a 1 kHz loop does not flood."""
from __future__ import annotations

import logging

log = logging.getLogger("deployer")


class OnceLog:
    """Remembers which problems were reported; ``reset()`` (at start) re-arms them."""

    def __init__(self) -> None:
        self.seen: set[str] = set()

    def warning(self, key: str, message: str) -> bool:
        """Log ``message`` at warning level the first time ``key`` occurs; True if logged."""
        if key in self.seen:
            return False
        self.seen.add(key)
        log.warning("%s", message)
        return True

    def reset(self) -> None:
        """Forget what was reported."""
        self.seen.clear()
