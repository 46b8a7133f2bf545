// getSimilarStates, step 1: past readings of the current state's perception names whose value
// lies within the per-perception threshold. $current: [{name, value, lo, hi}] where [lo, hi] is a
// slightly widened range for the index seek; abs() is the exact test. $exclude: the ids of the
// readings that give the current values. Newest first, total order (t_ns, id) desc, at most $limit.
// One row of parallel lists (ids, names, times): far cheaper to ship than thousands of rows.
UNWIND $current AS c
MATCH (p:Perception {run: $run, name: c.name})
WHERE p.value >= c.lo AND p.value <= c.hi
  AND abs(p.value - c.value) <= $threshold
  AND NOT p.id IN $exclude
WITH p.id AS id, p.name AS name, p.t_ns AS t_ns
ORDER BY t_ns DESC, id DESC
LIMIT $limit
RETURN collect(id) AS ids, collect(name) AS names, collect(t_ns) AS times
