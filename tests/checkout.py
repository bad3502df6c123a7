"""fswgen's own checkout as the tests see it: the repository root and its shipped modules (rapid_out/)."""

from pathlib import Path

REPO_ROOT = Path(__file__).resolve().parent.parent
RAPID_OUT = REPO_ROOT / "rapid_out"
