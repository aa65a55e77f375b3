"""The laws each rheology fit of a run left out, and why (from fit.yaml's ``fit_info``)."""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

from chuteflow.yaml_text import strict_load


def unfitted_laws(path: Path) -> dict[str, str]:
    """``{law: reason}`` of every law the fit file records as skipped."""
    data = strict_load(Path(path).read_text()) or {}
    info = data.get("fit_info") if isinstance(data, dict) else None
    if not isinstance(info, dict):
        return {}
    return {str(law): str(entry["skipped"]) for law, entry in info.items()
            if isinstance(entry, dict) and "skipped" in entry}


def report(paths: Iterable[Path]) -> list[str]:
    """One line per existing fit file that left laws out: the file, each law and its reason."""
    lines = []
    for path in paths:
        if Path(path).is_file() and (skipped := unfitted_laws(path)):
            reasons = "; ".join(f"{law}: {why}" for law, why in sorted(skipped.items()))
            lines.append(f"{path}: not fitted: {reasons}")
    return lines
