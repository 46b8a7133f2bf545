// Append to the State/Reward chain (SpecificSEQUENCE): $pairs = [[from_id, to_id], ...] in (t_ns, id) order.
UNWIND $pairs AS pair
MATCH (a:State|Reward {run: $run, id: pair[0]})
MATCH (b:State|Reward {run: $run, id: pair[1]})
MERGE (a)-[:SpecificSEQUENCE]->(b)
