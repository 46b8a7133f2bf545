// Insert one State/Reward ($id) into the SEQUENCE chain at its (t_ns, id) place, for an event that
// arrived after a later one was already linked. $tail: id of the chain's last node.
// Predecessor: the latest chain node before it; successor: the earliest linked node after it.
MATCH (n:State|Reward {run: $run, id: $id})
OPTIONAL MATCH (p:State|Reward {run: $run})
  WHERE p.t_ns <= n.t_ns AND (p.t_ns < n.t_ns OR p.id < n.id)
WITH n, p ORDER BY p.t_ns DESC, p.id DESC LIMIT 1
OPTIONAL MATCH (s:State|Reward {run: $run})
  WHERE s.t_ns >= n.t_ns AND (s.t_ns > n.t_ns OR s.id > n.id)
    AND (s.id = $tail OR (s)-[:SEQUENCE]->())
WITH n, p, s ORDER BY s.t_ns, s.id LIMIT 1
OPTIONAL MATCH (p)-[old:SEQUENCE]->(s)
DELETE old
FOREACH (_ IN CASE WHEN p IS NULL THEN [] ELSE [1] END | MERGE (p)-[:SEQUENCE]->(n))
FOREACH (_ IN CASE WHEN s IS NULL THEN [] ELSE [1] END | MERGE (n)-[:SEQUENCE]->(s))
