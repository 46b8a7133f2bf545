// After a bulk import: the importer leaves an empty list out (an empty CSV field is no value), the
// projector stores it as []. Every list property of projections.bulk.COLUMNS is set back to [] where
// missing (they are always lists). Run in an auto-commit transaction (IN TRANSACTIONS).
MATCH (n:Action|State)
WHERE (n:Action AND n.parents IS NULL)
   OR (n:State AND (n.perception_ids IS NULL OR n.names IS NULL OR n.values IS NULL OR n.action_ids IS NULL))
CALL (n) {
  FOREACH (_ IN CASE WHEN n:Action THEN [1] ELSE [] END | SET n.parents = coalesce(n.parents, []))
  FOREACH (_ IN CASE WHEN n:State THEN [1] ELSE [] END |
    SET n.perception_ids = coalesce(n.perception_ids, []), n.names = coalesce(n.names, []),
        n.values = coalesce(n.values, []), n.action_ids = coalesce(n.action_ids, []))
} IN TRANSACTIONS OF 10000 ROWS
