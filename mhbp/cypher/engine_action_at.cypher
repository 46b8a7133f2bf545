// Brainstorm: the macro-action at position $offset of the run's Actions in id order (a total
// order); only those of direction $direction when it is not null. Along the (run, id) constraint
// index (ordering by run too lets the planner use the index order).
MATCH (a:Action)
WHERE a.run = $run AND a.id IS NOT NULL AND ($direction IS NULL OR a.direction = $direction)
WITH a
ORDER BY a.run, a.id
SKIP $offset
LIMIT 1
RETURN a.id AS id, a.t_ns AS t_ns, a.calls AS calls, a.cost AS cost, a.direction AS direction
