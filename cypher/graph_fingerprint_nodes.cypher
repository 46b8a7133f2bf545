// Every node of one run except the :Projection bookkeeping node: labels and properties.
MATCH (n:Run|Parameter|Action|Perception|State|Reward {run: $run})
RETURN labels(n) AS labels, properties(n) AS props
