// Brainstorm: how many macro-actions (Action nodes) the run has in memory; only those of
// direction $direction when it is not null.
MATCH (a:Action {run: $run})
WHERE $direction IS NULL OR a.direction = $direction
RETURN count(a) AS n
