"""The append-only MCAP event log of mHBP: event types, writer, reader, recovery."""
