"""From records to what a person reads: episode tables and atomic CSV writes (episodes.py),
metrics such as t-intervals and eq. 19's R^2 (metrics.py), the figures (figures.py) and the
report builder that redraws reports/ from the CSVs alone (report.py)."""
