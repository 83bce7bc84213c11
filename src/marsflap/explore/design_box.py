"""Random designs over the paper's design space (Table 3's box), the inputs of the benchmarks."""

import numpy as np


def design_box(n, seed=20261213):
    """(mass, AR, k) of ``n`` random designs: mass log-uniform 1 g-1 kg, AR uniform 2-6, k uniform
    0.2-0.6 (the box of Pohly et al. 2021, Table 3); the same ``seed`` gives the same designs."""
    if not (isinstance(n, (int, np.integer)) and n >= 1):
        raise ValueError(f"n = {n!r} must be an integer >= 1 (number of designs)")
    rng = np.random.default_rng(seed)
    return (10.0 ** rng.uniform(-3.0, 0.0, n), rng.uniform(2.0, 6.0, n), rng.uniform(0.2, 0.6, n))
