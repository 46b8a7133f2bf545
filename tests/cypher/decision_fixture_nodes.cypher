// Tests and bench only: write synthetic episode-graph nodes in the CONTRACTS schema in one batch.
// $rows: [{label, id, t_ns, ...}] with label Action / Perception / State / Reward.
UNWIND $rows AS row
FOREACH (_ IN CASE WHEN row.label = 'Action' THEN [1] ELSE [] END |
  CREATE (:Action {run: $run, id: row.id, t_ns: row.t_ns, engine: row.engine, calls: row.calls,
                   source: row.source, parents: row.parents, cost: row.cost, direction: row.direction}))
FOREACH (_ IN CASE WHEN row.label = 'Perception' THEN [1] ELSE [] END |
  CREATE (:Perception {run: $run, id: row.id, t_ns: row.t_ns, name: row.name, value: row.value,
                       source: row.source, action_id: row.action_id}))
FOREACH (_ IN CASE WHEN row.label = 'State' THEN [1] ELSE [] END |
  CREATE (:State {run: $run, id: row.id, t_ns: row.t_ns, perception_ids: row.perception_ids,
                  names: row.names, values: row.values, action_ids: row.action_ids}))
FOREACH (_ IN CASE WHEN row.label = 'Reward' THEN [1] ELSE [] END |
  CREATE (:Reward {run: $run, id: row.id, t_ns: row.t_ns, value: row.value, source: row.source,
                   note: row.note, action_id: row.action_id}))
