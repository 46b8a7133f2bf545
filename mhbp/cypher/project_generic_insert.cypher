// Insert one Action/State/Reward ($id) into the GenericSEQUENCE chain at its (t_ns, id) place.
// $tail: id of the chain's last node.
MATCH (n:Action|State|Reward {run: $run, id: $id})
OPTIONAL MATCH (p:Action|State|Reward {run: $run})
  WHERE p.t_ns <= n.t_ns AND (p.t_ns < n.t_ns OR p.id < n.id)
WITH n, p ORDER BY p.t_ns DESC, p.id DESC LIMIT 1
OPTIONAL MATCH (s:Action|State|Reward {run: $run})
  WHERE s.t_ns >= n.t_ns AND (s.t_ns > n.t_ns OR s.id > n.id)
    AND (s.id = $tail OR (s)-[:GenericSEQUENCE]->())
WITH n, p, s ORDER BY s.t_ns, s.id LIMIT 1
OPTIONAL MATCH (p)-[old:GenericSEQUENCE]->(s)
DELETE old
FOREACH (_ IN CASE WHEN p IS NULL THEN [] ELSE [1] END | MERGE (p)-[:GenericSEQUENCE]->(n))
FOREACH (_ IN CASE WHEN s IS NULL THEN [] ELSE [1] END | MERGE (n)-[:GenericSEQUENCE]->(s))
