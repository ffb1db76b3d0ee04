"""The paper's experiment 2 (§V, Fig. 7, Table II) end to end on the built-in objects.

    python examples/experiment2.py [--out DIR] [--pictures] [--baseline]

The caged cup by its body to the ground (A2), the plier by a handle into the cup (B2, peg in
hole), the horse by a leg to the ground (C2) and by its body turned over (D2); two
demonstrations (A2 B2 C2 D2 and C2 D2 A2 B2) teach the TPG {(A2, B2), (C2, D2)}. The robot's
objects are other instances of the classes than the demonstrator's.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parent))
from experiment1 import main as _run  # noqa: E402  (one runner for the three experiments)


def main(argv: Sequence[str] | None = None) -> dict[str, Any]:
    return _run(argv, name="experiment2")


if __name__ == "__main__":
    sys.exit(0 if main()["plan_status"] == "success" else 1)
