// Take the lease on run $run for $owner when it is free, expired (server clock, ms), already
// $owner's, or held by $stale (an owner the caller found dead). One statement: two recorders can
// never both hold it. Returns the holder after the statement and how long its lease still runs.
MERGE (l:RunLease {run: $run})
  ON CREATE SET l.owner = $owner, l.expires = timestamp() + $ttl_ms
WITH l, (l.owner = $owner OR l.expires < timestamp() OR l.owner = $stale) AS free
SET l.owner = CASE WHEN free THEN $owner ELSE l.owner END,
    l.expires = CASE WHEN free THEN timestamp() + $ttl_ms ELSE l.expires END
RETURN l.owner AS owner, l.expires - timestamp() AS left_ms
