// One lease node per run id: the constraint makes two concurrent acquisitions of the same run id
// serialise on its index entry, so only one of them can create or take the lease.
CREATE CONSTRAINT run_lease_key IF NOT EXISTS FOR (l:RunLease) REQUIRE l.run IS UNIQUE
