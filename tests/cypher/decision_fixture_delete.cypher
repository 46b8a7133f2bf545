// Tests and bench only: delete one run's nodes in bounded transactions (auto-commit session).
MATCH (n:Run|Parameter|Action|Perception|State|Reward|Projection {run: $run})
CALL (n) {
  DETACH DELETE n
} IN TRANSACTIONS OF 10000 ROWS
