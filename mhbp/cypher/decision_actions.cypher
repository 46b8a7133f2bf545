// The Action nodes a plan replays: calls (JSON of thesis fig. 15), cost, direction, creation time.
UNWIND $ids AS aid
MATCH (a:Action {run: $run, id: aid})
RETURN a.id AS id, a.calls AS calls, a.cost AS cost, a.direction AS direction, a.t_ns AS t_ns
ORDER BY id
