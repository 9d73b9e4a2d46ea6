"""Measure the expected-error table `inspect` quotes and write cloudbake/expected_error.json
(cloudbake/bench/expected.py; README, "Depth maps and parallax blending"). Deterministic:
seeded clouds and views, so a rerun gives the same file. About 2 min on llvmpipe.

    PYTHONPATH=. python benchmarks/expected_error.py
"""

from cloudbake.bench.expected import expected_table, write_table
from cloudbake.gl.context import shared_context

if __name__ == "__main__":
    table = expected_table(shared_context())
    for kind, record in table["clouds"].items():
        for row in record["rows"]:
            print(kind, row)
    print(f"wrote {write_table(table)}")
