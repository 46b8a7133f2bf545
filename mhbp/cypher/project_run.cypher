// The run header: one Run node and its Parameter nodes (thesis table 11 names).
MERGE (r:Run {run: $run, id: $run})
SET r.experiment = $experiment, r.seed = $seed, r.body_name = $body_name,
    r.body_sha256 = $body_sha256, r.config = $config
WITH r
UNWIND $parameters AS prm
MERGE (p:Parameter {run: $run, id: prm.name})
SET p.name = prm.name, p.value = prm.value
