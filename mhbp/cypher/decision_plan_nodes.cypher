// The States and Actions of the plan a cycle chose ($state_ids, $action_ids: distinct ids), by id:
// what the plan expects to see after each macro-action, and what it replays (calls: the JSON of
// thesis fig. 15).
CALL () {
  UNWIND $state_ids AS sid
  MATCH (s:State {run: $run, id: sid})
  WITH s ORDER BY s.id
  RETURN collect([s.id, s.t_ns, s.names, s.values, s.action_ids]) AS states
}
CALL () {
  UNWIND $action_ids AS aid
  MATCH (a:Action {run: $run, id: aid})
  WITH a ORDER BY a.id
  RETURN collect([a.id, a.t_ns, a.calls, a.cost, a.direction]) AS actions
}
RETURN states, actions
