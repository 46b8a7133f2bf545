// The version of the APOC core plugin; used by `mhbp db status`.
RETURN apoc.version() AS version
