// The graph projector's tracking position for one run (no row: never projected).
MATCH (p:Projection {run: $run, name: 'graph'})
RETURN p.position AS position, p.chain_tail AS chain_tail, p.generic_tail AS generic_tail
