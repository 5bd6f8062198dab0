"""The TOML reader: the standard library's from Python 3.11, the tomli package (its origin, the same
API) on 3.10."""
try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    import tomli as tomllib

__all__ = ["tomllib"]
