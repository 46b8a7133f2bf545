// Every node of one run except the :Projection bookkeeping node: labels and properties.
// (`id IS NOT NULL` lets the planner seek the (run, id) constraint indexes instead of scanning labels.)
MATCH (n:Run|Parameter|Action|Perception|State|Reward {run: $run})
WHERE n.id IS NOT NULL
RETURN labels(n) AS labels, properties(n) AS props
