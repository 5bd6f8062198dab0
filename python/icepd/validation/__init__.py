"""The validation cases of `icepd validate` (docs/validation.md), one module per group; importing
them fills `icepd.validate.REGISTRY`."""
