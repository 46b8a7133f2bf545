// Node count per label for one run (the :Projection bookkeeping node included). The IS NOT NULL
// tests let the planner seek the (run, id) / (run, name) constraint indexes instead of scanning labels.
CALL () {
  MATCH (n:Run|Parameter|Action|Perception|State|Reward {run: $run}) WHERE n.id IS NOT NULL RETURN n
  UNION ALL
  MATCH (n:Projection {run: $run}) WHERE n.name IS NOT NULL RETURN n
}
UNWIND labels(n) AS label
RETURN label, count(*) AS n
ORDER BY label
