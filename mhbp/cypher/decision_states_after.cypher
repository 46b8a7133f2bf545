// For each point (t_ns, id) of the chain, the first State strictly after it in (t_ns, id) order:
// the State a cluster of readings (or a Reward) was followed by. $points: [{key, t_ns, id}].
// First the earliest such time along the (run, t_ns) index (ordering by run too lets the planner
// use the index order and stop at the first hit), then the smallest id at that time.
UNWIND $points AS pt
CALL (pt) {
  MATCH (s:State)
  WHERE s.run = $run AND s.t_ns >= pt.t_ns AND NOT (s.t_ns = pt.t_ns AND s.id <= pt.id)
  WITH s ORDER BY s.run, s.t_ns LIMIT 1
  WITH s.t_ns AS at
  MATCH (s:State)
  WHERE s.run = $run AND s.t_ns = at AND NOT (at = pt.t_ns AND s.id <= pt.id)
  RETURN s ORDER BY s.id LIMIT 1
}
RETURN pt.key AS key, s.id AS id, s.t_ns AS t_ns, s.action_ids AS action_ids
ORDER BY key
