"""Choosing one sweep case of a preset file by its label or its number (``--case``, the API's ``case=``)."""

from __future__ import annotations

import operator

from ..exceptions import CaseError
from .preset import PresetFile


def case_index(file: PresetFile, case: str | int) -> int:
    """The number (0-based, as the CSV's ``case`` column counts) of the case ``case`` names.

    ``case``: a sweep label (``"K_o = 100 N/m"``), or a number 0 … n−1 (negative counts from the end,
    as a Python index does; a string of digits that is not a label is read as a number).
    CaseError otherwise, listing the labels.
    """
    labels = [c.label for c in file.cases]
    n = len(labels)
    if isinstance(case, str):
        if case in labels:
            return labels.index(case)
        try:
            case = int(case.strip())
        except ValueError:
            have = ", ".join(f"'{label}'" for label in labels)
            raise CaseError(file.source, f"'{case[:60]}' is not a sweep label (have: {have}; or a number)") from None
    elif isinstance(case, bool) or not _is_index(case):
        raise CaseError(file.source, f"expected a sweep label or a case number, got {type(case).__name__}")
    index = operator.index(case)
    if not -n <= index < n:
        raise CaseError(file.source, f"number {index} is out of range ({n} case(s): 0 to {n - 1})")
    return index % n


def _is_index(value: object) -> bool:
    try:
        operator.index(value)
    except TypeError:
        return False
    return True
