// Whether there is enough in memory to brainstorm: the number of Action nodes, counted up to 2.
MATCH (a:Action {run: $run})
WITH a LIMIT 2
RETURN count(a) AS n
