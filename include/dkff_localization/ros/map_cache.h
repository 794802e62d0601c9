// The HD map elements the localizer matches detections against, by id and by distance. A MapSnapshot is
// immutable once built; the MapCache hands out the current snapshot and swaps in a new one atomically when a
// map message (the latched `map` topic or a `get_map_region` answer) arrives, so converters never see a map
// change half-way.
#pragma once

#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <unordered_map>
#include <vector>

#include <dkff_localization/HdMap.h>

#include "dkff_localization/core/types.h"
#include "dkff_localization/ros/geodetic.h"

namespace dkff_localization {

struct MapLandmarkElement {
  std::uint64_t id = 0;
  std::string type, subtype;
  core::Vector3 position_m = core::Vector3::Zero();
};

struct MapPolylineElement {
  std::uint64_t id = 0;
  std::string type, subtype;
  std::vector<core::Vector3> points_m;
  core::Vector3 min_m = core::Vector3::Zero(), max_m = core::Vector3::Zero();  ///< bounding box
};

class MapSnapshot {
 public:
  /// Builds the snapshot; elements with non-finite coordinates, id 0 or (polylines) fewer than 2 points are
  /// skipped and counted in skipped().
  explicit MapSnapshot(const HdMap& msg);

  const std::string& frameId() const { return frame_id_; }
  /// Projection and origin of the map (projection empty when the message left it empty).
  const GeodeticOrigin& origin() const { return origin_; }
  std::size_t numLandmarks() const { return landmarks_.size(); }
  std::size_t numPolylines() const { return polylines_.size(); }
  std::size_t skipped() const { return skipped_; }

  const MapLandmarkElement* landmark(std::uint64_t id) const;
  const MapPolylineElement* polyline(std::uint64_t id) const;

  /// Landmarks whose position lies within radius_m [m] (3D distance) of center.
  std::vector<const MapLandmarkElement*> landmarksNear(const core::Vector3& center_m, double radius_m) const;
  /// Polylines with at least one segment within radius_m (3D distance) of center; when `types` is non-empty
  /// only polylines whose type is in it.
  std::vector<const MapPolylineElement*> polylinesNear(const core::Vector3& center_m, double radius_m,
                                                       const std::vector<std::string>& types = {}) const;

 private:
  std::string frame_id_;
  GeodeticOrigin origin_;
  std::vector<MapLandmarkElement> landmarks_;
  std::vector<MapPolylineElement> polylines_;
  std::unordered_map<std::uint64_t, std::size_t> landmark_index_, polyline_index_;
  std::size_t skipped_ = 0;
};

using MapSnapshotConstPtr = std::shared_ptr<const MapSnapshot>;

/// Thread-safe holder of the current map, plus the bookkeeping of region requests: when the map comes from
/// `get_map_region`, a new region is wanted once the estimate has moved refresh_distance_m from the centre of
/// the current one.
class MapCache {
 public:
  MapSnapshotConstPtr get() const;
  /// Replaces the map. region_center_m is where a region was requested (ignored for a whole map).
  void set(MapSnapshotConstPtr map, const core::Vector3& region_center_m = core::Vector3::Zero());
  void clear();

  /// True when no region is loaded yet or position_m is refresh_distance_m [m] (horizontal) or more from the
  /// centre of the loaded one.
  bool needsRegion(const core::Vector3& position_m, double refresh_distance_m) const;

 private:
  mutable std::mutex mutex_;
  MapSnapshotConstPtr map_;
  core::Vector3 region_center_m_ = core::Vector3::Zero();
};

}  // namespace dkff_localization
