// Brainstorm: how many macro-actions (Action nodes) the run has in memory; only those of
// direction $direction when it is not null. The IS NOT NULL test lets the planner seek the
// (run, id) constraint index instead of scanning the Actions of every run.
MATCH (a:Action)
WHERE a.run = $run AND a.id IS NOT NULL AND ($direction IS NULL OR a.direction = $direction)
RETURN count(a) AS n
