// getCurrentState (thesis fig. 48): the run's newest $limit perception readings, newest first.
// Total order (t_ns, id) descending. The first part walks the (run, t_ns) index backwards
// (ordering by run too lets the planner use the index order) to find the oldest time among the
// newest $limit readings; the second part sorts only the readings since then.
MATCH (p:Perception)
WHERE p.run = $run AND p.t_ns IS NOT NULL
WITH p ORDER BY p.run DESC, p.t_ns DESC LIMIT $limit
WITH min(p.t_ns) AS since
MATCH (p:Perception)
WHERE p.run = $run AND p.t_ns >= since
RETURN p.id AS id, p.name AS name, p.value AS value, p.t_ns AS t_ns
ORDER BY t_ns DESC, id DESC
LIMIT $limit
