"""Built-in CSV column mappings (TOML package data)."""
