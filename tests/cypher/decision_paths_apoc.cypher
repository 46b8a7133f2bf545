// The reference for the episode memories' path walk (tests only; the application walks the chain
// as a list, projections/episode_memory/walk.py): the same paths expanded by APOC along the
// graph's own chain relationships.
// getPathsToRewards (thesis fig. 37, bounded): forward paths along the State/Reward chain from each
// similar State to Rewards, at most $max_hops relationships. APOC prunes while expanding
// (NODE_PATH uniqueness: no node twice on a path), and takes both the relationship type
// ($rel_filter = '<sequence_rel>>') and the bound as parameters, which a Cypher 5 pattern cannot.
// '>Reward' returns paths ending at a Reward and keeps expanding past it.
// $starts: [{id, rank}] (rank = position in the similar-state order).
// Total order: value desc, start rank, steps, node ids; at most $max_paths.
// For each kept path also: the first State after its final Reward (walking the chain on to the
// first State) with its action_ids, and the creation times of those Actions (the closing actions).
UNWIND $starts AS st
MATCH (s:State {run: $run, id: st.id})
CALL apoc.path.expandConfig(s, {
  relationshipFilter: $rel_filter,
  labelFilter: '>Reward',
  minLevel: 1,
  maxLevel: $max_hops,
  uniqueness: 'NODE_PATH'
}) YIELD path
WITH st, nodes(path) AS ns, length(path) AS steps
WITH st, steps, ns, [n IN ns WHERE n:Reward | n.value] AS rewards
WITH st, steps, ns, rewards,
     reduce(acc = 0.0, v IN rewards | acc + v) - steps * $cost_per_step AS value,
     [n IN ns | n.id] AS node_ids
ORDER BY value DESC, st.rank ASC, steps ASC, node_ids ASC
LIMIT $max_paths
CALL (ns) {
  WITH last(ns) AS end
  OPTIONAL CALL apoc.path.expandConfig(end, {
    relationshipFilter: $rel_filter, labelFilter: '/State', minLevel: 1, uniqueness: 'NODE_PATH', limit: 1
  }) YIELD path
  WITH last(nodes(path)) AS nxt
  OPTIONAL MATCH (a:Action {run: $run}) WHERE a.id IN coalesce(nxt.action_ids, [])
  WITH nxt, a ORDER BY a.id
  RETURN nxt.id AS next_state, coalesce(nxt.action_ids, []) AS next_actions,
         collect([a.id, a.t_ns]) AS next_action_times
}
RETURN st.id AS start, st.rank AS rank, steps, value, rewards, node_ids,
       [n IN tail(ns) | coalesce(n.action_ids, [])] AS action_lists,
       last(ns).t_ns AS end_t, last(ns).action_id AS end_action,
       next_state, next_actions, next_action_times
ORDER BY value DESC, rank ASC, steps ASC, node_ids ASC
