// Extend $owner's lease on run $run by $ttl_ms from now; renewed = 0 when it is no longer $owner's.
MATCH (l:RunLease {run: $run})
WHERE l.owner = $owner
SET l.expires = timestamp() + $ttl_ms
RETURN count(l) AS renewed
