"""index: the asset library (importing models, the descriptor index, lookup).

Public names: :class:`Asset` and :class:`MeshRef` (the asset record),
:class:`AssetIndex` (the persistent faiss + SQLite index), the readers of
Sweet Home 3D catalogues and of plain mesh files, the class of a new file from
its names and shape (:func:`classify_file`, ``FILE=LABEL``: :func:`parse_file_spec`),
a model with its materials and textures (:func:`load_textured`), a mesh file analysed once and
kept (:func:`analyse_file`), and the error classes.
"""

import lazy_loader

# names are imported on first use, so that a command imports only what it uses
__getattr__, __dir__, __all__ = lazy_loader.attach(
    __name__,
    submodules=['analysis', 'analysis_cache', 'asset', 'catalogue', 'classify', 'contact_sheet', 'cues', 'describer', 'errors', 'filespec', 'importer', 'javaprops', 'labels', 'materials', 'meshcache', 'meshfiles', 'meshio', 'migrations', 'pose', 'posing', 'safezip', 'sh3d_catalog', 'sources', 'store', 'sizes', 'templates', 'textured', 'units', 'upright'],
    submod_attrs={
        'analysis': ['FileAnalysis', 'analyse_file'],
        'asset': ['Asset', 'MeshRef', 'canonical_transform'],
        'classify': ['ClassGuess', 'classify_file', 'guess_class'],
        'cues': ['NameCue', 'file_cues'],
        'filespec': ['FileSpec', 'parse_file_spec'],
        'errors': ['ArchiveError', 'AssetError', 'CatalogueError', 'DataSourceError', 'FurnishError', 'MeshError'],
        'meshfiles': ['assets_from_path'],
        'sh3d_catalog': ['CatalogResult', 'load_default_catalogs', 'read_catalog'],
        'textured': ['TexturedModel', 'load_textured'],
        'store': ['AddReport', 'AssetIndex', 'Match'],
    },
)
