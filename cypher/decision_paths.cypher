// getPathsToRewards (thesis fig. 37, bounded): forward paths along the State/Reward chain from each
// similar State to Rewards, at most $max_hops relationships. APOC prunes while expanding
// (NODE_PATH uniqueness: no node twice on a path), and takes both the relationship type
// ($rel_filter = '<sequence_rel>>') and the bound as parameters, which a Cypher 5 pattern cannot.
// '>Reward' returns paths ending at a Reward and keeps expanding past it.
// $starts: [{id, rank}] (rank = position in the similar-state order).
// Total order: value desc, start rank, steps, node ids; at most $max_paths.
UNWIND $starts AS st
MATCH (s:State {run: $run, id: st.id})
CALL apoc.path.expandConfig(s, {
  relationshipFilter: $rel_filter,
  labelFilter: '>Reward',
  minLevel: 1,
  maxLevel: $max_hops,
  uniqueness: 'NODE_PATH'
}) YIELD path
WITH st, path, nodes(path) AS ns, length(path) AS steps
WITH st, steps, ns,
     [n IN ns WHERE n:Reward | n.value] AS rewards
WITH st, steps, ns, rewards,
     reduce(acc = 0.0, v IN rewards | acc + v) - steps * $cost_per_step AS value
RETURN st.id AS start, st.rank AS rank, steps, value, rewards,
       [n IN ns | n.id] AS node_ids,
       [n IN ns | CASE WHEN n:State THEN 'State' ELSE 'Reward' END] AS kinds,
       [n IN ns | n.t_ns] AS times,
       [n IN ns | coalesce(n.action_ids, [])] AS action_lists,
       [n IN ns | n.action_id] AS reward_actions
ORDER BY value DESC, rank ASC, steps ASC, node_ids ASC
LIMIT $max_paths
