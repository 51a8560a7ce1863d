"""synthesis: corpus readers, layout learning, online synthesis, CLI."""

import lazy_loader

#: the priors set synthesis reads when none is named: ``furnish arrange``, ``furnish priors show`` / ``graph`` /
#: ``pairs`` and :meth:`synthesis.learn.priors.LayoutPriors.load` alike (:mod:`synthesis.learn.defaults`
#: lists the sets)
DEFAULT_SET = "both"

# names are imported on first use, so that a command imports only what it uses
__getattr__, __dir__, _names = lazy_loader.attach(
    __name__,
    submodules=["batch", "cli", "corpus", "errors", "figures", "footprint", "html_page", "learn", "meshes", "online",
                "outputs", "readers", "render", "room", "schemas", "sh3d_content", "sh3d_out", "three_modules", "wall_panels"],
    submod_attrs={
        "errors": ["CorpusError", "RoomError"],
        "room": ["Opening", "PlacedObject", "Room", "Wall", "normalise_polygon", "shoelace_area", "wrap_angle"],
        "sh3d_out": ["write_sh3d"],
    },
)
__all__ = ["DEFAULT_SET", *_names]
