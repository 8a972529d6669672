"""How often the SIMD map kernels decline a configuration to the scalar kernel; prints JSON.

    python benchmarks/simd_declines.py [--n N] [--against REV]

For each SIMD chain family, the share of ``N`` seeded configurations that
``vibstab.maps._fast`` cannot certify in its fixed work (``todo``), on two samples:
``domain``, log-uniform over the whole parameter domains (zeta 1e-9 to 1e3, alpha and
beta 1e-6 to 1e8), and ``near_resonance`` (zeta 1e-5 to 1e-2, alpha 0.3 to 100, beta 1
to 100), where the crossings lie close together. Declined configurations are answered
by the full kernel, correctly but more slowly. ``--against REV`` adds the same shares for
the kernels of git revision ``REV`` (``benchmarks/ab_simd_kernel.py``).
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
from pathlib import Path

import numpy as np

from vibstab.maps import ChainStructure, _fast

sys.path.insert(0, str(Path(__file__).resolve().parent))
from ab_simd_kernel import _load_revision

FAMILIES = [("acceleration", 1, 0), ("velocity", 2, 0), ("velocity", 3, 0),
            ("displacement", 4, 0), ("velocity", 0, 2), ("acceleration", 2, 2),
            ("acceleration", 3, 1), ("velocity", 2, 2)]
SAMPLES = {"domain": ((-9, 3), (-6, 8), (-6, 8)),
           "near_resonance": ((-5, -2), (-0.5, 2), (0, 2))}


def _share(module, s: ChainStructure, arrays) -> float:
    zeta, alphas, betas = arrays
    n = zeta.size
    g, w, todo = np.empty(n), np.empty(n), np.empty(n, dtype=bool)
    module.kernel_for(s)(zeta, alphas or (zeta,), betas or (zeta,), g, w, todo)
    return float(todo.mean())


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--n", type=int, default=200_000)
    ap.add_argument("--against", default=None)
    args = ap.parse_args()
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        old = _load_revision(args.against, Path(tmp)) if args.against else None
        for f, hp, lp in FAMILIES:
            s = ChainStructure(f, hp, lp)
            row: dict[str, object] = {"structure": s.describe()}
            for name, (lz, la, lb) in SAMPLES.items():
                rng = np.random.default_rng(3)
                arrays = (10 ** rng.uniform(*lz, args.n),
                          tuple(10 ** rng.uniform(*la, args.n) for _ in range(hp)),
                          tuple(10 ** rng.uniform(*lb, args.n) for _ in range(lp)))
                row[f"declined_{name}"] = _share(_fast, s, arrays)
                if old is not None:
                    row[f"declined_{name}_{args.against}"] = _share(old, s, arrays)
            rows.append(row)
    print(json.dumps({"command": "python benchmarks/simd_declines.py " + " ".join(sys.argv[1:]),
                      "configurations": args.n, "results": rows}, indent=1))


if __name__ == "__main__":
    main()
