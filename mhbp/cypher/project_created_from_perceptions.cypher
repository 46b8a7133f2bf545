// CREATED (Action -> Perception) for new perceptions whose Action exists; $ids: perception ids.
UNWIND $ids AS pid
MATCH (p:Perception {run: $run, id: pid})
MATCH (a:Action {run: $run, id: p.action_id})
MERGE (a)-[:CREATED]->(p)
