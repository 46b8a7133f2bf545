// For each point (t_ns, id) of the chain, the first State strictly after it in (t_ns, id) order:
// the State a cluster of readings (or a Reward) was followed by. $points: [{key, t_ns, id}].
UNWIND $points AS pt
CALL (pt) {
  MATCH (s:State {run: $run})
  WHERE s.t_ns >= pt.t_ns AND NOT (s.t_ns = pt.t_ns AND s.id <= pt.id)
  RETURN s
  ORDER BY s.t_ns, s.id
  LIMIT 1
}
RETURN pt.key AS key, s.id AS id, s.t_ns AS t_ns, s.names AS names, s.values AS values,
       s.action_ids AS action_ids
ORDER BY key
