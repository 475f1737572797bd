"""The paper as data: its claims (``paper_tables/claims.yaml``) and its tables' rows and columns
(``paper_tables/structure.yaml``), read strictly."""
