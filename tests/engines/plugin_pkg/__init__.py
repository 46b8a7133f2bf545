"""An engine that lives outside ``mhbp``: found only through a config (``"package.module:Class"``) or an entry point."""
