// Before a bulk rebuild stops the server: the runs whose lease is still running (a live recording).
MATCH (l:RunLease) WHERE l.expires > timestamp()
RETURN l.run AS run, l.owner AS owner, l.expires - timestamp() AS left_ms
ORDER BY run
