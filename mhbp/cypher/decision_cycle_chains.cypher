// getSimilarStates' last step and the chain from each similar State, in one statement.
// $points: [[t_ns, id]] of the ranked clusters' newest readings, best first. For each point the
// first State strictly after it in (t_ns, id) order, along the (run, t_ns) index (ordering by run
// too lets the planner use the index order); those States, each at its best rank, without
// $state_id and the $picked ones of earlier points, the best $want of them. For each, the chain
// from it as two ordered lists along the time indexes (the chain is every State and Reward in
// (t_ns, id) order; the client merges them, as decision_chain_from): the first $max_hops + 1
// States from it (itself first: enough to hold the next State after any Reward within $max_hops)
// and the first $max_hops Rewards after it. Then the creation times of the macro-actions of each
// Reward's next State (the first State after it in the list): a path's closing actions.
UNWIND range(0, size($points) - 1) AS k
CALL (k) {
  WITH $points[k] AS pt
  MATCH (s:State)
  WHERE s.run = $run AND s.t_ns >= pt[0] AND NOT (s.t_ns = pt[0] AND s.id <= pt[1])
  WITH s ORDER BY s.run, s.t_ns, s.id LIMIT 1
  RETURN s
}
WITH s, min(k) AS rank
WHERE s.id <> $state_id AND NOT s.id IN $picked
WITH s, rank ORDER BY rank LIMIT $want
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
