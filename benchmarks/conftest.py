import numpy as np
import pytest

from slipadapt import Grid, SLIPParams
from slipadapt.kernels.layout import N_OUT


@pytest.fixture(scope="session")
def grid_inputs():
    """The paper's 1600 starts as flat arrays, with output buffers."""
    params = SLIPParams()
    alpha, k = Grid().pairs()
    return params, alpha, k, np.empty(alpha.size, np.int64), np.empty((alpha.size, N_OUT))
