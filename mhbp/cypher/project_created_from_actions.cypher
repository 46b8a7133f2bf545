// CREATED (Action -> Perception) for new actions whose perceptions were projected earlier; $ids: action ids.
UNWIND $ids AS aid
MATCH (a:Action {run: $run, id: aid})
MATCH (p:Perception {run: $run, action_id: aid})
MERGE (a)-[:CREATED]->(p)
