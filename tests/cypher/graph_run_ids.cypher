// Every run id in the database (tests of mhbp project --rebuild, which replaces the whole graph).
MATCH (r:Run) RETURN r.run AS run ORDER BY run
