// Delete one run's nodes and relationships in bounded transactions (run in an auto-commit session).
// The IS NOT NULL tests let the planner seek the constraint indexes instead of scanning labels.
CALL () {
  MATCH (n:Run|Parameter|Action|Perception|State|Reward {run: $run}) WHERE n.id IS NOT NULL RETURN n
  UNION ALL
  MATCH (n:Projection {run: $run}) WHERE n.name IS NOT NULL RETURN n
}
CALL (n) {
  DETACH DELETE n
} IN TRANSACTIONS OF 5000 ROWS
