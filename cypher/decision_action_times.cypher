// Creation times of the given Action nodes: a path's closing macro-actions must predate its Reward.
UNWIND $ids AS aid
MATCH (a:Action {run: $run, id: aid})
RETURN a.id AS id, a.t_ns AS t_ns
ORDER BY id
