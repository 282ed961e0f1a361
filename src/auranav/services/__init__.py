"""The beacon (topology queries) and the field server (leg key -> fields)."""
