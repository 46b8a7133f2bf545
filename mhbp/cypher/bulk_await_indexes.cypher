// After a bulk import: wait until every index is populated (the constraints' included).
CALL db.awaitIndexes($seconds)
