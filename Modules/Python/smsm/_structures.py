# Models of several structures in the Python package: the checks of smsm.generate(labels=[...]) and the per-label
# view of a label map that smsm.segment returns for such a model.
"""Several structures at once: one label map in, one label map out."""

import numbers
from typing import Any, Dict, List, Sequence

import numpy as np


def check_labels(name: str, value: Any) -> List[int]:
    """The labels of ``generate(labels=[...])``: at least two distinct whole numbers from 1 to 65535."""
    if isinstance(value, (str, bytes)) or not isinstance(value, (Sequence, np.ndarray)):
        raise ValueError(f"{name}: give a list of label values, such as [11, 12, 13]")
    labels = []
    for item in value:
        if isinstance(item, bool) or not isinstance(item, numbers.Real) or float(item) != int(item) \
                or not 1 <= int(item) <= 65535:
            raise ValueError(f"{name}: {item!r} is not a label (a whole number from 1 to 65535)")
        labels.append(int(item))
    if len(labels) < 2:
        raise ValueError(f"{name}: a model of several structures needs at least two labels ({len(labels)} given); "
                         "for one structure use label=")
    if len(set(labels)) != len(labels):
        raise ValueError(f"{name}: a label is given twice: {labels}")
    return labels


def check_not_both(params: Dict[str, Any]) -> None:
    """``label`` (one structure) and ``labels`` (several) exclude each other."""
    if params.get("label") is not None and params.get("labels") is not None:
        raise ValueError("generate: give label= (one structure) or labels= (several), not both")


def per_label_volumes(label_map: np.ndarray, voxel_volume: float) -> Dict[int, float]:
    """The volume (mm^3) of each label of a label map."""
    values, counts = np.unique(np.asarray(label_map), return_counts=True)
    return {int(v): float(c) * voxel_volume for v, c in zip(values, counts) if v != 0}
