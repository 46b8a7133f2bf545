// The given States (ids distinct): their perception values (parallel names/values lists, what a
// plan expects to see after each of its macro-actions), time and action ids.
UNWIND $ids AS sid
MATCH (s:State {run: $run, id: sid})
RETURN s.id AS id, s.t_ns AS t_ns, s.names AS names, s.values AS values, s.action_ids AS action_ids
ORDER BY id
