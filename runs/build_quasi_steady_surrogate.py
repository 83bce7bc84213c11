"""Regenerate the shipped quasi-steady (LOW FIDELITY) data set and surrogate networks.

    python runs/build_quasi_steady_surrogate.py            # writes src/marsflap/surrogate/data/quasi_steady
    python runs/build_quasi_steady_surrogate.py --out DIR  # anywhere else
    python runs/build_quasi_steady_surrogate.py --phase-only   # only the phase model (phase.json, phase_pc*)

Reproduces section 2.4.1 of Pohly et al. (2021) on the quasi-steady stand-in for their NS data:
125 cases on the 5x5x5 grid, 100/25 split with a fixed seed, an ensemble of 3-64-64-1 networks per
output, eq. 7 errors on the 25 held-out cases.  Beside them the phase-resolved model of C_L, C_M,flap,
C_M,pitch over the cycle (marsflap.surrogate.phase_model: POD of the Fourier coefficients, one
ensemble per score), which FlappingPower(power_model='eq16-18') needs.
"""

import argparse
import json
import time
from pathlib import Path

from marsflap.physics.moment_harmonics import N_HARMONICS_DEFAULT
from marsflap.surrogate import phase_model, quasi_steady_source
from marsflap.surrogate.build import train_model
from marsflap.surrogate.registry import MODELS


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=MODELS["quasi-steady"])
    parser.add_argument("--members", type=int, default=5)
    parser.add_argument("--levels", type=int, default=5, help="grid levels per input (5 = the paper's 125 cases)")
    parser.add_argument("--phase-only", action="store_true", help="train only the phase-resolved model")
    parser.add_argument("--harmonics", type=int, default=N_HARMONICS_DEFAULT,
                        help="harmonics of the phase-resolved histories")
    args = parser.parse_args(argv)
    t0 = time.perf_counter()
    if not args.phase_only:
        ds = quasi_steady_source.generate(levels=args.levels)
        # the shipped quasi-steady C_P networks were fitted with a linear output (log_outputs=())
        metrics = train_model(ds, args.out, n_members=args.members, log_outputs=())
        print(json.dumps({o: m["test_eq7"] for o, m in metrics.items()}, indent=2))
    phase_ds = phase_model.quasi_steady_phase_dataset(levels=args.levels, n_harmonics=args.harmonics)
    model = phase_model.train_phase_model(phase_ds, args.out, n_harmonics=args.harmonics, n_members=args.members)
    print(f"phase model: {model.manifest['n_modes']} modes, held-out errors "
          + json.dumps(model.manifest["metrics"]["test"], indent=1))
    print(f"wrote {args.out} in {time.perf_counter() - t0:.0f} s")


if __name__ == "__main__":
    main()
