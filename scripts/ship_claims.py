"""Write data/claims.json from one or more verify-thesis folders (their claims.json rows, merged).

    mhbp verify-thesis --seeds 0-9 --length both -o out/claims
    .venv/bin/python scripts/ship_claims.py out/claims

With more folders, their rows are put together (an experiment at one length may come from one
folder only), e.g. the shipped lengths on seeds 0-9 and experiment 11 at the thesis's three hours
on the seeds a machine had time for:

    .venv/bin/python scripts/ship_claims.py out/claims out/claims-3h

Prints the merged table (data/claims.json is written through a temporary file).
"""

from __future__ import annotations

import sys
from pathlib import Path


def main() -> None:
    from mhbp.errors import MhbpError
    from mhbp.report.claims import CLAIMS_JSON, SHIPPED_CLAIMS, load_claims, merge, outputs
    from mhbp.report.claims_run import row_line
    from mhbp.sweep.manifest import write_atomic

    folders = [Path(a) for a in sys.argv[1:]]
    if not folders:
        raise SystemExit(__doc__)
    try:
        claims = merge([load_claims(f / CLAIMS_JSON) for f in folders])
    except MhbpError as exc:
        raise SystemExit(f"error: {exc}") from None
    write_atomic(SHIPPED_CLAIMS, outputs(claims)[CLAIMS_JSON])
    for row in claims.rows:
        print(row_line(row, claims.min_share))
    print(f"wrote {SHIPPED_CLAIMS} ({len(claims.rows)} rows, seeds {','.join(map(str, claims.seeds))})")


if __name__ == "__main__":
    main()
