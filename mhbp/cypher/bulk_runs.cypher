// After a bulk import (mhbp project --rebuild): each run's Run node, its Parameter nodes and its
// tracking position, as GraphProjector leaves them after the whole log ($runs: [{run, experiment,
// seed, body_name, body_sha256, config, parameters: [{name, value}], position, chain_tail, generic_tail}]).
// CREATE, not MERGE: the database is fresh and holds one log per run.
UNWIND $runs AS h
CREATE (r:Run {run: h.run, id: h.run})
SET r.experiment = h.experiment, r.seed = h.seed, r.body_name = h.body_name,
    r.body_sha256 = h.body_sha256, r.config = h.config
CREATE (pos:Projection {run: h.run, name: 'graph'})
SET pos.position = h.position, pos.chain_tail = h.chain_tail, pos.generic_tail = h.generic_tail
WITH h
UNWIND h.parameters AS prm
CREATE (p:Parameter {run: h.run, id: prm.name})
SET p.name = prm.name, p.value = prm.value
