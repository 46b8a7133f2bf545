// A probe node for checking that the local server writes (tests of `mhbp db`).
CREATE (:MhbpProbe {run: $run, value: $value})
