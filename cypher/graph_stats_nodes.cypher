// Node count per label for one run (the :Projection bookkeeping node included).
MATCH (n:Run|Parameter|Action|Perception|State|Reward|Projection {run: $run})
UNWIND labels(n) AS label
RETURN label, count(*) AS n
ORDER BY label
