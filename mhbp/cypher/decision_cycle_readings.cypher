// A Decision cycle's first read: decision_similar_readings (the past readings matching the current
// state, newest first, along the (run, name, value) index; see there) and the action count up to 2.
CALL () {
  UNWIND $current AS c
  MATCH (p:Perception {run: $run, name: c.name})
  WHERE p.value >= c.lo AND p.value <= c.hi
    AND abs(p.value - c.value) <= $threshold
    AND NOT p.id IN $exclude
  WITH p.id AS id, p.name AS name, p.t_ns AS t_ns
  ORDER BY t_ns DESC, id DESC
  LIMIT $limit
  RETURN collect(id) AS ids, collect(name) AS names, collect(t_ns) AS times
}
CALL () {
  MATCH (a:Action)
  WHERE a.run = $run AND a.id IS NOT NULL  // seeks the (run, id) constraint index, not every run's Actions
  WITH a LIMIT 2
  RETURN count(a) AS action_count
}
RETURN ids, names, times, action_count
