// Perception nodes (one per PerceptionRecorded); $rows: [{id, t_ns, name, value, source, action_id}].
UNWIND $rows AS row
MERGE (p:Perception {run: $run, id: row.id})
SET p.t_ns = row.t_ns, p.name = row.name, p.value = row.value, p.source = row.source,
    p.action_id = row.action_id
