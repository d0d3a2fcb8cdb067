"""What the panel shows about comparisons: the one running and the last result per scene.

Kept in memory only (not in the file): a comparison leaves the scene exactly as it was.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from .records import Snapshot


@dataclass
class Shown:
    status: str
    folder: str
    rows: list[tuple[str, float, float]] = field(default_factory=list)  # label, s, RMSE
    message: str = ""
    done: int = 0
    total: int = 0


SHOWN: dict[str, Shown] = {}
RUNNING: set[str] = set()  # scenes with a modal comparison under way


def publish(scene_name: str, snapshot: Snapshot) -> None:
    SHOWN[scene_name] = Shown(
        status=snapshot.status, folder=str(snapshot.out), message=snapshot.message,
        rows=[(r.label, r.seconds, r.rmse) for r in snapshot.results],
        done=snapshot.done, total=snapshot.total)


def clear() -> None:
    SHOWN.clear()
    RUNNING.clear()
