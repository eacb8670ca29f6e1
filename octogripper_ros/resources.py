"""Where the package's config files are: the source tree, or the installed share directory."""

from __future__ import annotations

from pathlib import Path

PACKAGE = "octogripper_ros"


def package_dir(folder: str, *parts: str) -> Path:
    """<folder>/<parts> (config, urdf, ...) of the source checkout if there is one, else of
    the ament install's share directory."""
    source = Path(__file__).resolve().parents[1] / folder
    if source.is_dir():
        return source.joinpath(*parts)
    from ament_index_python.packages import get_package_share_directory

    return Path(get_package_share_directory(PACKAGE), folder, *parts)


def config_dir(*parts: str) -> Path:
    """config/<parts> of the source checkout if there is one, else of the ament install."""
    return package_dir("config", *parts)


def config_file(kind: str, name_or_path: str) -> Path:
    """A path as given (a YAML name or any name with a '/'), or `name` looked up in
    config/<kind>/<name>.yaml."""
    path = Path(name_or_path)
    if path.suffix in (".yaml", ".yml") or "/" in name_or_path:
        return path
    return config_dir(kind) / f"{name_or_path}.yaml"


def missing_name(kind: str, name_or_path: str) -> str:
    """'' unless `name_or_path` is a name config/<kind> has no file for; then why, with the
    names it has."""
    if Path(name_or_path).suffix in (".yaml", ".yml") or config_file(kind, name_or_path).exists():
        return ""
    names = sorted(p.stem for p in config_dir(kind).glob("*.yaml"))
    return f"does not exist; config/{kind} has: {', '.join(names)}"
