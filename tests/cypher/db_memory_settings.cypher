// Tests only: the server's transaction memory caps (mhbp/graphdb/conf.py writes them).
SHOW SETTINGS YIELD name, value
WHERE name IN ['dbms.memory.transaction.total.max', 'db.memory.transaction.max']
RETURN name, value
ORDER BY name
