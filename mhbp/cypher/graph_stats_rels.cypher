// Relationship count per type for one run (relationships leaving the run's nodes).
MATCH (a:Run|Parameter|Action|Perception|State|Reward {run: $run})-[r]->()
WHERE a.id IS NOT NULL
RETURN type(r) AS type, count(*) AS n
ORDER BY type
