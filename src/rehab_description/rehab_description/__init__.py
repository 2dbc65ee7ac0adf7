"""LOPES robot description: the shared URDF and a Pinocchio model wrapper (no ROS imports)."""
from pathlib import Path

__all__ = ['urdf_path']

_PACKAGE = 'rehab_description'
_URDF_NAME = 'lopes.urdf'


def urdf_path() -> str:
    """Return the absolute path of the LOPES URDF.

    Looks first in the source tree (``<pkg>/urdf/lopes.urdf`` next to this Python package),
    then in the installed share directory found through ``ament_index_python`` if available.

    Returns:
        Absolute path to ``lopes.urdf``.

    Raises:
        FileNotFoundError: if neither location holds the file.
    """
    source = Path(__file__).resolve().parent.parent / 'urdf' / _URDF_NAME
    if source.is_file():
        return str(source)
    try:
        from ament_index_python.packages import get_package_share_directory
        share = Path(get_package_share_directory(_PACKAGE)) / 'urdf' / _URDF_NAME
        if share.is_file():
            return str(share)
    except (ImportError, LookupError, ValueError):
        pass
    raise FileNotFoundError(f'{_URDF_NAME} not found in the source tree or the {_PACKAGE} share dir')
