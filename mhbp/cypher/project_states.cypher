// State nodes (one per StateCreated); names/values are parallel lists sorted by name.
UNWIND $rows AS row
MERGE (s:State {run: $run, id: row.id})
SET s.t_ns = row.t_ns, s.perception_ids = row.perception_ids, s.names = row.names,
    s.values = row.values, s.action_ids = row.action_ids
