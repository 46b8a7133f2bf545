// The graph projector's tracking position, written in the same transaction as each batch.
// chain_tail / generic_tail: [t_ns, id] of the last node of each chain, or null.
MERGE (p:Projection {run: $run, name: 'graph'})
SET p.position = $position, p.chain_tail = $chain_tail, p.generic_tail = $generic_tail
