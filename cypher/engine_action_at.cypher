// Brainstorm: the macro-action at position $offset of the run's Actions in id order (a total order).
MATCH (a:Action {run: $run})
WITH a
ORDER BY a.id
SKIP $offset
LIMIT 1
RETURN a.id AS id, a.calls AS calls
