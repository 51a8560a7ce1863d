"""Corpus readers: each converts one source into :class:`synthesis.room.Room` objects.

=====================  ==========================================================
module                 reads
=====================  ==========================================================
``sh3d_home``          Sweet Home 3D ``Home.xml``, ``.sh3d``, the jar's example homes
``sh3d_file``          a user's home whole: its document, content archive, rooms by name
``sh3d_place``         the Sweet Home 3D placement chain (piece meshes and sizes)
``ithor``              iTHOR / RoboTHOR rooms from the procthor wheel
``procthor_truth``     the wheel's hand-authored asset groups and placement annotations
``front3d``            3D-FRONT house JSON
=====================  ==========================================================
"""

from .front3d import read_front_folder, read_front_house
from .ithor import load_ithor
from .procthor_truth import asset_group_pairs, placement_annotations
from .report import ReaderResult, Skipped
from .sh3d_file import Sh3dHome, read_sh3d
from .sh3d_home import load_example_homes, read_home_file, read_home_xml

__all__ = [
    "ReaderResult",
    "Skipped",
    "load_example_homes",
    "read_home_file",
    "read_home_xml",
    "read_sh3d",
    "Sh3dHome",
    "load_ithor",
    "asset_group_pairs",
    "placement_annotations",
    "read_front_house",
    "read_front_folder",
]
