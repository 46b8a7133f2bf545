// Does the configured database answer? (open_driver checks it once per connection).
RETURN 1 AS ok
