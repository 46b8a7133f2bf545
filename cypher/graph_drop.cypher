// Delete one run's nodes and relationships in bounded transactions (run in an auto-commit session).
MATCH (n:Run|Parameter|Action|Perception|State|Reward|Projection {run: $run})
CALL (n) {
  DETACH DELETE n
} IN TRANSACTIONS OF 5000 ROWS
