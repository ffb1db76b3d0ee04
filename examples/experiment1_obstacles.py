"""Experiment 1 among static obstacles (§V, Fig. 6) end to end on the built-in objects.

    python examples/experiment1_obstacles.py [--out DIR] [--pictures] [--baseline]

Experiment 1's task (TPG {(A1, B1)}) planned for the WAM in a robot scene with the static boxes of
the paper's Fig. 6: a pillar beside the table and a low wall behind the objects.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent))
from experiment1 import main as _run  # noqa: E402  (one runner for the three experiments)


def main(argv: Sequence[str] | None = None) -> dict[str, Any]:
    return _run(argv, name="experiment1_obstacles")


if __name__ == "__main__":
    sys.exit(0 if main()["plan_status"] == "success" else 1)
