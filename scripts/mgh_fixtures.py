#!/usr/bin/env python3
"""Oracle for the LM solver on MINPACK's test set (the 18 Moré–Garbow–Hillstrom least-squares
problems, 53 starts of MINPACK's test driver lmddrv).

Writes crates/rsffd/tests/data/mgh_oracle.json: one entry per start, in the driver's order, with
  - "problem", "n", "m", "factor": the start (MINPACK numbering 1–18; factor 1, 10, 100);
  - "minpack": MINPACK lmder1's result from the driver's published summary (tol = sqrt(eps),
    maxfev = 100 (n + 1)): "ssq" (final L2 norm squared), "nfev", "njev", "info";
  - "published": the minima f* = sum f_i^2 that Moré, Garbow & Hillstrom (1981, §3) list for the
    problem at these dimensions (several where they list local minima or limits), or null where
    they list none (Chebyquad with n = 1, m = 8).

Sources: the summary table printed by MINPACK's Fortran driver lmddrv (MINPACK-1, Argonne 1980,
as shipped with its reference output, e.g. cminpack examples/ref/lmddrv.fortran.ref), copied
verbatim below; the minima of Moré, Garbow & Hillstrom, "Testing unconstrained optimization
software", ACM TOMS 7(1), 1981, with the closed forms they give for problems 1–3.

Usage (from the repository root):
    python3 scripts/mgh_fixtures.py
"""

import json
import pathlib

OUT = pathlib.Path(__file__).resolve().parent.parent / "crates/rsffd/tests/data/mgh_oracle.json"

# The driver's data file: problem, n, m, number of starts (x0, 10 x0, 100 x0).
DRIVER = """
    1    5   10    1
    1    5   50    1
    2    5   10    1
    2    5   50    1
    3    5   10    1
    3    5   50    1
    4    2    2    3
    5    3    3    3
    6    4    4    3
    7    2    2    3
    8    3   15    3
    9    4   11    3
   10    3   16    2
   11    6   31    3
   11    9   31    3
   11   12   31    3
   12    3   10    1
   13    2   10    1
   14    4   20    3
   15    1    8    3
   15    8    8    1
   15    9    9    1
   15   10   10    1
   16   10   10    3
   16   30   30    1
   16   40   40    1
   17    5   33    1
   18   11   65    1
"""

# "summary of 53 calls to lmder1": nprob n m nfev njev info final-L2-norm.
MINPACK = """
    1    5   10     3     2     3   2.2360680e+00
    1    5   50     3     2     3   6.7082039e+00
    2    5   10     3     2     1   1.4638501e+00
    2    5   50     3     2     1   3.4826302e+00
    3    5   10     3     2     1   1.9097274e+00
    3    5   50     3     2     1   3.6917294e+00
    4    2    2    21    16     4   0.0000000e+00
    4    2    2     8     5     2   0.0000000e+00
    4    2    2     6     4     2   0.0000000e+00
    5    3    3    11     8     2   9.9365231e-17
    5    3    3    20    15     2   1.0446727e-19
    5    3    3    19    16     2   3.4526556e-29
    6    4    4   500   499     5  3.3916607e-167
    6    4    4    76    68     4   3.6588477e-37
    6    4    4    77    68     4   9.3192613e-35
    7    2    2    14     8     1   6.9988752e+00
    7    2    2    19    12     1   6.9988752e+00
    7    2    2    24    17     1   6.9988752e+00
    8    3   15     6     5     1   9.0635960e-02
    8    3   15    37    36     1   4.1747687e+00
    8    3   15    14    13     1   4.1747687e+00
    9    4   11    18    16     1   1.7535838e-02
    9    4   11    78    70     1   3.2052193e-02
    9    4   11   500   382     5   1.7535838e-02
   10    3   16   126   116     3   9.3779451e+00
   10    3   16   400   346     5   7.9509584e+02
   11    6   31     8     7     1   4.7829594e-02
   11    6   31    14    13     1   4.7829594e-02
   11    6   31    15    14     1   4.7829594e-02
   11    9   31     8     7     3   1.1831146e-03
   11    9   31    19    15     1   1.1831146e-03
   11    9   31    19    16     3   1.1831146e-03
   11   12   31    10     9     3   2.1731040e-05
   11   12   31    13    12     2   2.1731040e-05
   11   12   31    34    28     2   2.1731040e-05
   12    3   10     7     6     2   2.8529818e-16
   13    2   10    21    12     1   1.1151779e+01
   14    4   20   254   236     1   2.9295429e+02
   14    4   20    53    42     1   2.9295427e+02
   14    4   20   237   221     1   2.9295431e+02
   15    1    8     1     1     4   1.8862380e+00
   15    1    8    29    28     1   1.8842482e+00
   15    1    8    47    46     1   1.8842482e+00
   15    8    8    39    20     1   5.9303236e-02
   15    9    9    12     9     2   1.2137434e-16
   15   10   10    25    12     1   8.0647100e-02
   16   10   10    14    12     2   8.6625859e-15
   16   10   10    13     8     2   5.0009355e-15
   16   10   10    22    20     2   5.3290705e-15
   16   30   30    19    14     2   1.4827859e-13
   16   40   40    19    14     2   2.0245354e-13
   17    5   33    18    15     1   7.3924926e-03
   18   11   65    16    12     1   2.0034404e-01
"""


def published(problem, n, m):
    """The minima f* that Moré, Garbow & Hillstrom list (their problem numbers in comments)."""
    if problem == 1:  # (32) linear, full rank
        return [m - n]
    if problem == 2:  # (33) linear, rank 1
        return [m * (m - 1) / (2 * (2 * m + 1))]
    if problem == 3:  # (34) linear, rank 1 with zero columns and rows
        return [(m * m + 3 * m - 6) / (2 * (2 * m - 3))]
    table = {
        4: [0.0],  # (1) Rosenbrock
        5: [0.0],  # (7) helical valley
        6: [0.0],  # (13) Powell singular
        7: [0.0, 48.9842],  # (2) Freudenstein-Roth: global, and local at (11.41, -0.8968)
        8: [8.21487e-3, 17.4286],  # (8) Bard: and 17.4286 at (0.8406, -inf, -inf)
        9: [3.07505e-4, 1.02734e-3],  # (15) Kowalik-Osborne: and 1.02734e-3 at (+inf, -14.07, -inf, -inf)
        10: [87.9458],  # (10) Meyer
        12: [0.0],  # (12) Box 3-D
        13: [124.362],  # (6) Jennrich-Sampson, m = 10
        14: [85822.2],  # (16) Brown-Dennis, m = 20
        16: [0.0, 1.0],  # (27) Brown almost-linear: and 1 at (0, ..., 0, n + 1)
        17: [5.46489e-5],  # (17) Osborne 1
        18: [4.01377e-2],  # (19) Osborne 2
    }
    if problem in table:
        return table[problem]
    if problem == 11:  # (20) Watson
        return [{6: 2.28767e-3, 9: 1.39976e-6, 12: 4.72238e-10}[n]]
    if problem == 15:  # (35) Chebyquad, m = n: 0 for n <= 7 and n = 9
        return {8: [3.51687e-3], 9: [0.0], 10: [6.50395e-3]}.get(n) if m == n else None
    raise ValueError(problem)


def main():
    starts = []
    for line in DRIVER.strip().splitlines():
        problem, n, m, tries = map(int, line.split())
        starts += [(problem, n, m, 10.0**k) for k in range(tries)]
    rows = [line.split() for line in MINPACK.strip().splitlines()]
    assert len(rows) == len(starts) == 53
    out = []
    for (problem, n, m, factor), row in zip(starts, rows):
        assert tuple(map(int, row[:3])) == (problem, n, m)
        nfev, njev, info = map(int, row[3:6])
        fnorm = float(row[6].replace("D", "e"))
        out.append(
            {
                "problem": problem,
                "n": n,
                "m": m,
                "factor": factor,
                "minpack": {"ssq": fnorm * fnorm, "nfev": nfev, "njev": njev, "info": info},
                "published": published(problem, n, m),
            }
        )
    OUT.write_text(json.dumps(out, indent=1) + "\n")
    print(f"wrote {OUT} ({len(out)} starts)")


if __name__ == "__main__":
    main()
