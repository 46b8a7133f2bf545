// One Decision Engine cycle's reads in one statement (the neo4j memory's one round trip per cycle):
// the same answers as decision_similar_readings → clustering and ranking (mhbp/engines/similarity.py)
// → decision_states_after → decision_paths → decision_state_values / decision_actions, plus the
// action count (up to 2). Parameters as in those files, and $window_ns, $min_names, $max_similar,
// $state_id. Every ORDER BY is a total order; the ranked clusters stream in rank order into the
// State lookup, so DISTINCT keeps the first occurrence and LIMIT stops once $max_similar are found.
CALL () {
  UNWIND $current AS c
  MATCH (p:Perception {run: $run, name: c.name})
  WHERE p.value >= c.lo AND p.value <= c.hi
    AND abs(p.value - c.value) <= $threshold
    AND NOT p.id IN $exclude
  WITH p.id AS id, p.name AS name, p.t_ns AS t_ns
  ORDER BY t_ns DESC, id DESC
  LIMIT $limit
  RETURN reverse(collect({id: id, name: name, t: t_ns})) AS rs
}
// clusters: each starts at its oldest reading and takes every following one within $window_ns of it
WITH rs, reduce(acc = {starts: [], st: null}, i IN range(0, size(rs) - 1) |
       CASE WHEN acc.st IS NULL OR rs[i].t - acc.st > $window_ns
            THEN {starts: acc.starts + [i], st: rs[i].t} ELSE acc END).starts AS starts
CALL (rs, starts) {
  UNWIND range(0, size(starts) - 1) AS k
  WITH rs[starts[k]..CASE WHEN k + 1 < size(starts) THEN starts[k + 1] ELSE size(rs) END] AS members
  WITH size(members) AS n, size(apoc.coll.toSet([m IN members | m.name])) AS names, last(members) AS lastr
  WHERE names >= $min_names
  WITH lastr ORDER BY n DESC, names DESC, lastr.t DESC, lastr.id DESC
  CALL (lastr) {
    MATCH (s:State)
    WHERE s.run = $run AND s.t_ns >= lastr.t AND NOT (s.t_ns = lastr.t AND s.id <= lastr.id)
    WITH s ORDER BY s.run, s.t_ns LIMIT 1
    WITH s.t_ns AS at
    MATCH (s:State)
    WHERE s.run = $run AND s.t_ns = at AND NOT (at = lastr.t AND s.id <= lastr.id)
    RETURN s.id AS sid ORDER BY s.id LIMIT 1
  }
  WITH sid WHERE sid <> $state_id
  WITH DISTINCT sid
  LIMIT $max_similar
  RETURN collect(sid) AS similar
}
CALL (similar) {
  UNWIND range(0, size(similar) - 1) AS rank
  MATCH (s:State {run: $run, id: similar[rank]})
  CALL apoc.path.expandConfig(s, {
    relationshipFilter: $rel_filter,
    labelFilter: '>Reward',
    minLevel: 1,
    maxLevel: $max_hops,
    uniqueness: 'NODE_PATH'
  }) YIELD path
  WITH rank, s.id AS start, nodes(path) AS ns, length(path) AS steps
  WITH rank, start, steps, ns, [n IN ns WHERE n:Reward | n.value] AS rewards
  WITH rank, start, steps, ns, rewards,
       reduce(acc = 0.0, v IN rewards | acc + v) - steps * $cost_per_step AS value,
       [n IN ns | n.id] AS node_ids
  ORDER BY value DESC, rank ASC, steps ASC, node_ids ASC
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
  WITH rank, start, steps, ns, rewards, value, node_ids, next_state, next_actions, next_action_times
  ORDER BY value DESC, rank ASC, steps ASC, node_ids ASC
  RETURN collect({
    start: start, rank: rank, steps: steps, value: value, rewards: rewards, node_ids: node_ids,
    action_lists: [n IN tail(ns) | coalesce(n.action_ids, [])],
    end_t: last(ns).t_ns, end_action: last(ns).action_id,
    next_state: next_state, next_actions: next_actions, next_action_times: next_action_times
  }) AS paths
}
WITH similar, paths,
     reduce(acc = [], p IN paths | acc + tail(p.node_ids)
            + CASE WHEN p.next_state IS NULL THEN [] ELSE [p.next_state] END) AS sids,
     reduce(acc = [], p IN paths | acc + reduce(x = [], l IN p.action_lists | x + l) + p.next_actions
            + CASE WHEN p.end_action IS NULL THEN [] ELSE [p.end_action] END) AS aids
CALL (sids) {
  UNWIND apoc.coll.toSet(sids) AS sid
  MATCH (s:State {run: $run, id: sid})
  WITH s ORDER BY s.id
  RETURN collect({id: s.id, t_ns: s.t_ns, names: s.names, values: s.values, action_ids: s.action_ids}) AS states
}
CALL (aids) {
  UNWIND apoc.coll.toSet(aids) AS aid
  MATCH (a:Action {run: $run, id: aid})
  WITH a ORDER BY a.id
  RETURN collect({id: a.id, calls: a.calls, cost: a.cost, direction: a.direction, t_ns: a.t_ns}) AS actions
}
CALL () {
  MATCH (a:Action {run: $run})
  WITH a LIMIT 2
  RETURN count(a) AS action_count
}
RETURN similar, paths, states, actions, action_count
