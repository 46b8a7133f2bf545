// Every relationship leaving a node of one run: type, endpoint keys (labels, id) and properties.
MATCH (a:Run|Parameter|Action|Perception|State|Reward {run: $run})-[r]->(b)
WHERE a.id IS NOT NULL
RETURN type(r) AS type, labels(a) AS a_labels, a.id AS a_id, b.run AS b_run,
       labels(b) AS b_labels, b.id AS b_id, properties(r) AS props
