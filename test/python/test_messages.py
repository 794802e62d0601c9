"""The message definitions are a public contract (docs/ARCHITECTURE.md, "The message contract"): names, fields
and types."""
from dkff_localization.msg import (HdMap, ImageLine, ImageLineArray, ImagePoint, ImagePointArray, MapLandmark,
                                   MapPolyline, PointDetection, PointDetectionArray, RoadHeight, SteeringAngle)
from dkff_localization.srv import GetMapRegion, GetMapRegionRequest


def fields(msg_type):
    return dict(zip(msg_type.__slots__, msg_type._slot_types))


def test_detection_messages_keep_their_contract():
    assert fields(PointDetection) == {"map_id": "uint64", "position": "geometry_msgs/Point",
                                      "covariance": "float64[9]"}
    assert fields(PointDetectionArray)["detections"] == "dkff_localization/PointDetection[]"
    assert fields(ImagePoint) == {"map_id": "uint64", "u": "float64", "v": "float64", "covariance": "float64[4]"}
    assert fields(ImagePointArray)["points"] == "dkff_localization/ImagePoint[]"
    assert fields(ImageLine) == {"map_id": "uint64", "rho": "float64", "gamma": "float64",
                                 "covariance": "float64[4]", "endpoints": "float64[4]"}
    assert fields(ImageLineArray)["lines"] == "dkff_localization/ImageLine[]"


def test_vehicle_messages_keep_their_contract():
    assert fields(SteeringAngle) == {"header": "std_msgs/Header", "angle": "float64", "variance": "float64"}
    assert fields(RoadHeight) == {"header": "std_msgs/Header", "distance": "float64", "height": "float64",
                                  "variance": "float64"}


def test_map_messages_keep_their_contract():
    assert fields(MapPolyline) == {"id": "uint64", "type": "string", "subtype": "string",
                                   "points": "geometry_msgs/Point[]"}
    assert fields(MapLandmark) == {"id": "uint64", "type": "string", "subtype": "string",
                                   "position": "geometry_msgs/Point"}
    f = fields(HdMap)
    assert f["projection"] == "string" and f["origin_latitude"] == "float64"
    assert f["polylines"] == "dkff_localization/MapPolyline[]" and f["landmarks"] == "dkff_localization/MapLandmark[]"
    assert fields(GetMapRegionRequest) == {"center": "geometry_msgs/Point", "radius": "float64"}
    assert GetMapRegion._response_class().map.__class__ is HdMap
