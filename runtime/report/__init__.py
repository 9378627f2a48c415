"""``lilo report``: a run's trace as one self-contained HTML page (see ``docs/report.md``)."""
