// getCurrentState (thesis fig. 48): the run's newest perception readings, newest first.
// $limit = decision.state_perceptions. Total order: (t_ns, id) descending.
MATCH (p:Perception {run: $run})
RETURN p.id AS id, p.name AS name, p.value AS value, p.t_ns AS t_ns
ORDER BY p.t_ns DESC, p.id DESC
LIMIT $limit
