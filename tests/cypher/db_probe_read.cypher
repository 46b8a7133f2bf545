// The probe nodes of one run (tests of `mhbp db`).
MATCH (p:MhbpProbe {run: $run})
RETURN p.value AS value
ORDER BY value
