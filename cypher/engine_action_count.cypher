// Brainstorm: how many macro-actions (Action nodes) the run has in memory.
MATCH (a:Action {run: $run})
RETURN count(a) AS n
