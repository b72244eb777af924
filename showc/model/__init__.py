"""Records and small queries that every stage shares; nothing here imports a later stage."""
