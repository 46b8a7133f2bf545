// Append to the GenericSEQUENCE chain through Action, State and Reward nodes in (t_ns, id) order.
UNWIND $pairs AS pair
MATCH (a:Action|State|Reward {run: $run, id: pair[0]})
MATCH (b:Action|State|Reward {run: $run, id: pair[1]})
MERGE (a)-[:GenericSEQUENCE]->(b)
