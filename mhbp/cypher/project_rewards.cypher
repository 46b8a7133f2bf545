// Reward nodes (one per FeedbackGiven; a penalty is a negative value).
UNWIND $rows AS row
MERGE (r:Reward {run: $run, id: row.id})
SET r.t_ns = row.t_ns, r.value = row.value, r.source = row.source, r.note = row.note,
    r.action_id = row.action_id
