// The chain from each start State ($starts: ids; rank = position in the list) as two ordered lists
// along the time indexes, and the creation times of each Reward's next State's macro-actions:
// decision_cycle_chains for given starts (see there). A start that is not a State of the run has
// no entry.
UNWIND range(0, size($starts) - 1) AS rank
MATCH (s:State {run: $run, id: $starts[rank]})
CALL (s) {
  MATCH (x:State)
  WHERE x.run = $run AND x.t_ns >= s.t_ns AND NOT (x.t_ns = s.t_ns AND x.id < s.id)
  WITH x ORDER BY x.run, x.t_ns, x.id LIMIT $max_hops + 1
  RETURN collect([x.id, x.t_ns, coalesce(x.action_ids, [])]) AS states
}
CALL (s) {
  MATCH (r:Reward)
  WHERE r.run = $run AND r.t_ns >= s.t_ns AND NOT (r.t_ns = s.t_ns AND r.id < s.id)
  WITH r ORDER BY r.run, r.t_ns, r.id LIMIT $max_hops
  RETURN collect([r.id, r.t_ns, r.value, r.action_id]) AS rewards
}
// a Reward's place on the chain from the start: the Rewards and States before it; only those within
// $max_hops end a path, and the first State after each holds its closing actions
WITH rank, s, states, rewards,
     reduce(acc = [], j IN range(0, size(rewards) - 1) |
       CASE WHEN j + size([x IN states WHERE x[1] < rewards[j][1] OR (x[1] = rewards[j][1] AND x[0] < rewards[j][0])])
                 <= $max_hops
            THEN acc + coalesce(head([x IN states WHERE x[1] > rewards[j][1]
                                      OR (x[1] = rewards[j][1] AND x[0] > rewards[j][0])])[2], [])
            ELSE acc END) AS closing
WITH collect([rank, s.id, states, rewards]) AS starts, collect(closing) AS closings
CALL (closings) {
  UNWIND closings AS ids
  UNWIND ids AS aid
  WITH DISTINCT aid
  MATCH (a:Action {run: $run, id: aid})
  RETURN collect([a.id, a.t_ns]) AS created
}
RETURN starts, created
