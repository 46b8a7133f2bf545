// After a bulk import: nodes per label and relationships per type in the whole database (count
// store lookups), to check the import holds what was written.
CALL () {
  MATCH (n:Run) RETURN 'Run' AS what, count(n) AS n
  UNION ALL MATCH (n:Parameter) RETURN 'Parameter' AS what, count(n) AS n
  UNION ALL MATCH (n:Projection) RETURN 'Projection' AS what, count(n) AS n
  UNION ALL MATCH (n:Action) RETURN 'Action' AS what, count(n) AS n
  UNION ALL MATCH (n:Perception) RETURN 'Perception' AS what, count(n) AS n
  UNION ALL MATCH (n:State) RETURN 'State' AS what, count(n) AS n
  UNION ALL MATCH (n:Reward) RETURN 'Reward' AS what, count(n) AS n
  UNION ALL MATCH ()-[r:SEQUENCE]->() RETURN 'SEQUENCE' AS what, count(r) AS n
  UNION ALL MATCH ()-[r:SpecificSEQUENCE]->() RETURN 'SpecificSEQUENCE' AS what, count(r) AS n
  UNION ALL MATCH ()-[r:CREATED]->() RETURN 'CREATED' AS what, count(r) AS n
  UNION ALL MATCH ()-[r:GenericSEQUENCE]->() RETURN 'GenericSEQUENCE' AS what, count(r) AS n
  UNION ALL MATCH (n) RETURN 'all nodes' AS what, count(n) AS n
  UNION ALL MATCH ()-[r]->() RETURN 'all relationships' AS what, count(r) AS n
}
RETURN what, n
