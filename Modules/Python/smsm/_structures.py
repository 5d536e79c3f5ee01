# Models of several structures in the Python package: the check of a list setting (smsm.generate(labels=[...]))
# and the per-label view of a label map that smsm.segment returns for such a model.
"""Several structures at once: one label map in, one label map out."""

from typing import Any, Callable, Dict, List, Sequence

import numpy as np


def check_list(name: str, value: Any, check_item: Callable[[str, Any], Any]) -> List[Any]:
    """A list setting of the library's tables (``labels=[11, 12, 13]``): a sequence whose items pass the entry's
    number check; the library checks the rest (at least two labels, each once)."""
    if isinstance(value, (str, bytes)) or not isinstance(value, (Sequence, np.ndarray)):
        raise ValueError(f"{name}: give a list of numbers, such as [11, 12, 13]")
    return [check_item(name, item) for item in value]


def check_not_both(params: Dict[str, Any]) -> None:
    """``label`` (one structure) and ``labels`` or ``all_labels`` (several) exclude each other."""
    if params.get("label") is not None and (params.get("labels") is not None or params.get("all_labels")):
        raise ValueError("generate: give label= (one structure) or labels= / all_labels= (several), not both")


def per_label_volumes(label_map: np.ndarray, voxel_volume: float) -> Dict[int, float]:
    """The volume (mm^3) of each label of a label map."""
    values, counts = np.unique(np.asarray(label_map), return_counts=True)
    return {int(v): float(c) * voxel_volume for v, c in zip(values, counts) if v != 0}
