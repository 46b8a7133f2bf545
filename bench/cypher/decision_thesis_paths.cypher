// The thesis's own query (fig. 37), for the benchmark only: unbounded, undirected [:SEQUENCE*]
// from the start States, with the DISTINCT post-filter that removes cyclic paths after matching.
MATCH path = (s:State {run: $run})-[:SEQUENCE*]-(r:Reward)
WHERE s.id IN $starts
UNWIND nodes(path) AS n
WITH path, size(collect(DISTINCT n)) AS testLength
WHERE testLength = length(path) + 1
RETURN count(path) AS paths
