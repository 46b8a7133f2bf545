// Tests and bench only: link State/Reward pairs of the chain with the relationship type $rel
// (a parameter, hence APOC). $pairs: [[from_id, to_id], ...].
UNWIND $pairs AS pair
MATCH (a:State|Reward {run: $run, id: pair[0]})
MATCH (b:State|Reward {run: $run, id: pair[1]})
CALL apoc.create.relationship(a, $rel, {}, b) YIELD rel
RETURN count(rel) AS links
