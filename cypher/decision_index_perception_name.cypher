// Index for getSimilarStates: readings of one perception name in a value range, per run.
CREATE INDEX decision_perception_name_value IF NOT EXISTS FOR (p:Perception) ON (p.run, p.name, p.value)
