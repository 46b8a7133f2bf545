"""Write the golden summary of the thesis-scale experiment 11 (not shipped as a log: its size).

    mhbp record experiment-11 --seed 1 --sim-seconds 10800 --tutor scripted -o exp11-3h.mcap
    .venv/bin/python scripts/thesis_scale_golden.py exp11-3h.mcap

Writes data/golden/thesis-scale/experiment-11.json (event counts, fingerprint and the
per-simulated-minute curves of mhbp/report/minute_curves.py, whole run and first 10 minutes) and
the curves' PNG next to the log. A log cut short (Ctrl-C, or a .partial still being written) is
summarised as far as it goes; the summary says how far (sim_seconds).
"""

from __future__ import annotations

import sys
from pathlib import Path


def main() -> None:
    from mhbp.paths import DATA_DIR
    from mhbp.replay.shipped import write_golden
    from mhbp.report.minute_curves import plot, summary
    from recorders.reader import open_log

    log = Path(sys.argv[1])
    reader = open_log(log)
    record = summary(reader.events())
    record["log"] = "not shipped (mhbp record experiment-11 --seed 1 --sim-seconds 10800 --tutor scripted)"
    record["log_complete"] = reader.status().complete
    out = DATA_DIR / "golden" / "thesis-scale" / "experiment-11.json"
    write_golden(record, out)
    png = plot(record["minutes"], log.with_name(log.name.split(".")[0] + "-minutes.png"),
               f"experiment-11, seed {record['seed']}, {record['sim_seconds'] / 60:.0f} simulated minutes")
    print(f"{out}: {record['sim_seconds']:.0f} s simulated, {sum(record['events'].values())} events; {png}")


if __name__ == "__main__":
    main()
