// Action nodes (one per MacroActionCreated); $rows: [{id, t_ns, engine, calls, source, parents, cost, direction}].
UNWIND $rows AS row
MERGE (a:Action {run: $run, id: row.id})
SET a.t_ns = row.t_ns, a.engine = row.engine, a.calls = row.calls, a.source = row.source,
    a.parents = row.parents, a.cost = row.cost, a.direction = row.direction
