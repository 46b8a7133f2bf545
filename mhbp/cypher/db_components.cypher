// The server's components and versions (run on the system database); used by `mhbp db status`.
CALL dbms.components() YIELD name, versions, edition
RETURN name, versions, edition
ORDER BY name
