// Delete the probe nodes of one run (tests of `mhbp db`).
MATCH (p:MhbpProbe {run: $run})
DELETE p
