// The perception values (parallel names/values lists) of the given States: what a plan expects
// to see after each of its macro-actions.
UNWIND $ids AS sid
MATCH (s:State {run: $run, id: sid})
RETURN s.id AS id, s.names AS names, s.values AS values
ORDER BY id
