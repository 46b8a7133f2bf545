// Give back $owner's lease on run $run (nothing happens when another owner holds it now).
MATCH (l:RunLease {run: $run})
WHERE l.owner = $owner
DELETE l
