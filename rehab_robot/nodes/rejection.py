"""How a node words a rejected input in its (throttled) warning."""
from __future__ import annotations

import numpy as np

from ..core.errors import InvalidInput


def describe_invalid(exc: InvalidInput) -> str:
    """The rejection in one line: a large offending array is shown by its shape, not dumped."""
    value = exc.value
    if isinstance(value, np.ndarray) and value.size > 8:
        value = f'<array of shape {value.shape}>'
    return f'{exc.what} = {value}: {exc.why}'
