// How many distinct perception names one run has perceived so far (the curiosity engine's novelty count).
MATCH (p:Perception {run: $run})
RETURN count(DISTINCT p.name) AS names
