"""Reading a run folder's metrics.csv (one row per step, split and metric), for
the tools that tabulate and plot it (candidates.py, model_card.py,
plot_campaign.py)."""

import csv
import sys

COLUMNS = {"step", "split", "metric", "value"}


def rows(path, tool):
    """Yields (step, split, metric, value) of each row; exits with a message
    naming `tool` and the file if it lacks one of the columns."""
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        missing = COLUMNS - set(reader.fieldnames or [])
        if missing:
            sys.exit(f"{tool}: {path} is not a metrics.csv (missing columns {', '.join(sorted(missing))})")
        for r in reader:
            yield int(r["step"]), r["split"], r["metric"], float(r["value"])
