// One flush of the graph projector as one statement (SpecificSEQUENCE chain): the batch's nodes, CREATED links,
// chain appends and the tracking position. Empty lists skip a part; $header is [] or [one run header].
// $actions/$perceptions/$states/$rewards: rows as in project_actions … project_rewards;
// $created_pids/$created_aids: ids for CREATED; $pairs/$generic_pairs: [[from_id, to_id], …].
CALL () {
  UNWIND $header AS h
  MERGE (r:Run {run: $run, id: $run})
  SET r.experiment = h.experiment, r.seed = h.seed, r.body_name = h.body_name,
      r.body_sha256 = h.body_sha256, r.config = h.config
  WITH h
  UNWIND h.parameters AS prm
  MERGE (p:Parameter {run: $run, id: prm.name})
  SET p.name = prm.name, p.value = prm.value
}
CALL () {
  UNWIND $actions AS row
  MERGE (a:Action {run: $run, id: row.id})
  SET a.t_ns = row.t_ns, a.engine = row.engine, a.calls = row.calls, a.source = row.source,
      a.parents = row.parents, a.cost = row.cost, a.direction = row.direction
}
CALL () {
  UNWIND $perceptions AS row
  MERGE (p:Perception {run: $run, id: row.id})
  SET p.t_ns = row.t_ns, p.name = row.name, p.value = row.value, p.source = row.source,
      p.action_id = row.action_id
}
CALL () {
  UNWIND $states AS row
  MERGE (s:State {run: $run, id: row.id})
  SET s.t_ns = row.t_ns, s.perception_ids = row.perception_ids, s.names = row.names,
      s.values = row.values, s.action_ids = row.action_ids
}
CALL () {
  UNWIND $rewards AS row
  MERGE (r:Reward {run: $run, id: row.id})
  SET r.t_ns = row.t_ns, r.value = row.value, r.source = row.source, r.note = row.note,
      r.action_id = row.action_id
}
CALL () {
  UNWIND $created_pids AS pid
  MATCH (p:Perception {run: $run, id: pid})
  MATCH (a:Action {run: $run, id: p.action_id})
  MERGE (a)-[:CREATED]->(p)
}
CALL () {
  UNWIND $created_aids AS aid
  MATCH (a:Action {run: $run, id: aid})
  MATCH (p:Perception {run: $run, action_id: aid})
  MERGE (a)-[:CREATED]->(p)
}
CALL () {
  UNWIND $pairs AS pair
  MATCH (a:State|Reward {run: $run, id: pair[0]})
  MATCH (b:State|Reward {run: $run, id: pair[1]})
  MERGE (a)-[:SpecificSEQUENCE]->(b)
}
CALL () {
  UNWIND $generic_pairs AS pair
  MATCH (a:Action|State|Reward {run: $run, id: pair[0]})
  MATCH (b:Action|State|Reward {run: $run, id: pair[1]})
  MERGE (a)-[:GenericSEQUENCE]->(b)
}
MERGE (pos:Projection {run: $run, name: 'graph'})
SET pos.position = $position, pos.chain_tail = $chain_tail, pos.generic_tail = $generic_tail
