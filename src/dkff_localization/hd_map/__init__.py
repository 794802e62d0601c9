"""HD map: loading (Lanelet2 OSM, YAML), a spatial index for region queries, and ROS message conversion."""
from .loader import DEFAULT_EXCLUDED_TYPES, elevation_from_dict, load_map
from .model import HdMapData, Landmark, MapError, Polyline
from .spatial_index import SpatialIndex
from .yaml_loader import load_yaml, save_yaml

__all__ = ["DEFAULT_EXCLUDED_TYPES", "HdMapData", "Landmark", "MapError", "Polyline", "SpatialIndex",
           "elevation_from_dict", "load_map", "load_yaml", "save_yaml"]
