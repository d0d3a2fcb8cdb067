"""What the panel shows about comparisons: the one running and the last result per scene.

Kept in memory only (not in the file): a comparison leaves the scene exactly as it was.
"""

from __future__ import annotations

from dataclasses import dataclass, field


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


def publish(scene_name: str, session) -> None:
    SHOWN[scene_name] = Shown(
        status=session.status, folder=str(session.out), message=session.message,
        rows=[(r["label"], r["seconds"], r["rmse"]) for r in session.results],
        done=session.index, total=len(session.items))


def clear() -> None:
    SHOWN.clear()
    RUNNING.clear()
