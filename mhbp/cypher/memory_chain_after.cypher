// The chain's States and Rewards strictly after the point ($t_ns, $id), at most $limit, in the
// total order (t_ns, id): the transitions since a point, as the graph engine learns from them.
// Each label along its (run, t_ns) index (ordering by run too lets the planner use the index
// order), then the two merged. A State has value/source/action_id null, a Reward empty lists.
CALL () {
  MATCH (s:State)
  WHERE s.run = $run AND s.t_ns >= $t_ns AND NOT (s.t_ns = $t_ns AND s.id <= $id)
  WITH s ORDER BY s.run, s.t_ns, s.id LIMIT $limit
  RETURN 'State' AS kind, s.id AS id, s.t_ns AS t_ns, s.names AS names, s.values AS values,
         s.action_ids AS action_ids, null AS value, null AS source, null AS action_id
  UNION ALL
  MATCH (r:Reward)
  WHERE r.run = $run AND r.t_ns >= $t_ns AND NOT (r.t_ns = $t_ns AND r.id <= $id)
  WITH r ORDER BY r.run, r.t_ns, r.id LIMIT $limit
  RETURN 'Reward' AS kind, r.id AS id, r.t_ns AS t_ns, [] AS names, [] AS values,
         [] AS action_ids, r.value AS value, r.source AS source, r.action_id AS action_id
}
RETURN kind, id, t_ns, names, values, action_ids, value, source, action_id
ORDER BY t_ns, id
LIMIT $limit
