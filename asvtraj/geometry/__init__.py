"""The shapes every stage speaks of, in the water plane: boxes, obstacles, strips, the hull's
footprint, and the exact distances between them (numpy and shapely; no FCL).

The names below are what this stage offers the stages after it, each loaded on first use;
inside the package, code imports them from their modules.
"""

import lazy_loader

__getattr__, __dir__, __all__ = lazy_loader.attach(__name__, submod_attrs={
    "shapes": ["Box", "Strip", "rotation", "rectangle_corners", "box_corners", "segment_box",
        "polyline_length", "arc_lengths", "wrap_angle"],
    "obstacles": ["Obstacle", "Cuboid", "Cylinder", "Polygon", "polygon_problem",
        "polygon_obstacles"],
    "hull": ["hull_corners", "hull_area_margin", "swept_hull"],
    "distance": ["point_signed_distance", "point_segment_distance", "convex_signed_distance",
        "footprint_signed_distance", "obstacles_signed_distance"],
})
