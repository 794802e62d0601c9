#include "dkff_localization/ros/map_cache.h"

#include <algorithm>
#include <limits>

namespace dkff_localization {

namespace {

core::Vector3 toVector(const geometry_msgs::Point& p) { return core::Vector3(p.x, p.y, p.z); }

/// Distance from c to the segment a-b [m].
double segmentDistance(const core::Vector3& a, const core::Vector3& b, const core::Vector3& c) {
  const core::Vector3 ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((c - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + t * ab - c).norm();
}

}  // namespace

MapSnapshot::MapSnapshot(const HdMap& msg) : frame_id_(msg.header.frame_id) {
  origin_.projection = msg.projection;
  origin_.latitude_deg = msg.origin_latitude;
  origin_.longitude_deg = msg.origin_longitude;
  origin_.altitude_m = msg.origin_altitude;

  landmarks_.reserve(msg.landmarks.size());
  for (const auto& l : msg.landmarks) {
    const core::Vector3 p = toVector(l.position);
    if (l.id == 0 || !p.allFinite() || landmark_index_.count(l.id)) {
      ++skipped_;
      continue;
    }
    landmark_index_[l.id] = landmarks_.size();
    landmarks_.push_back({l.id, l.type, l.subtype, p});
  }

  polylines_.reserve(msg.polylines.size());
  for (const auto& pl : msg.polylines) {
    MapPolylineElement e{pl.id, pl.type, pl.subtype, {}, {}, {}};
    bool finite = true;
    for (const auto& q : pl.points) {
      e.points_m.push_back(toVector(q));
      finite = finite && e.points_m.back().allFinite();
    }
    if (pl.id == 0 || e.points_m.size() < 2 || !finite || polyline_index_.count(pl.id)) {
      ++skipped_;
      continue;
    }
    e.min_m = e.max_m = e.points_m.front();
    for (const auto& q : e.points_m) {
      e.min_m = e.min_m.cwiseMin(q);
      e.max_m = e.max_m.cwiseMax(q);
    }
    polyline_index_[pl.id] = polylines_.size();
    polylines_.push_back(std::move(e));
  }
}

const MapLandmarkElement* MapSnapshot::landmark(std::uint64_t id) const {
  const auto it = landmark_index_.find(id);
  return it == landmark_index_.end() ? nullptr : &landmarks_[it->second];
}

const MapPolylineElement* MapSnapshot::polyline(std::uint64_t id) const {
  const auto it = polyline_index_.find(id);
  return it == polyline_index_.end() ? nullptr : &polylines_[it->second];
}

std::vector<const MapLandmarkElement*> MapSnapshot::landmarksNear(const core::Vector3& center_m,
                                                                  double radius_m) const {
  std::vector<const MapLandmarkElement*> out;
  const double r2 = radius_m * radius_m;
  for (const auto& l : landmarks_) {
    if ((l.position_m - center_m).squaredNorm() <= r2) out.push_back(&l);
  }
  return out;
}

std::vector<const MapPolylineElement*> MapSnapshot::polylinesNear(const core::Vector3& center_m, double radius_m,
                                                                  const std::vector<std::string>& types) const {
  std::vector<const MapPolylineElement*> out;
  for (const auto& pl : polylines_) {
    if (!types.empty() && std::find(types.begin(), types.end(), pl.type) == types.end()) continue;
    // Bounding-box test first: most polylines of a large map are far away.
    const core::Vector3 gap = (pl.min_m - center_m).cwiseMax(center_m - pl.max_m).cwiseMax(0.0);
    if (gap.norm() > radius_m) continue;
    for (std::size_t i = 0; i + 1 < pl.points_m.size(); ++i) {
      if (segmentDistance(pl.points_m[i], pl.points_m[i + 1], center_m) <= radius_m) {
        out.push_back(&pl);
        break;
      }
    }
  }
  return out;
}

MapSnapshotConstPtr MapCache::get() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return map_;
}

void MapCache::set(MapSnapshotConstPtr map, const core::Vector3& region_center_m) {
  std::lock_guard<std::mutex> lock(mutex_);
  map_ = std::move(map);
  region_center_m_ = region_center_m;
}

void MapCache::clear() {
  std::lock_guard<std::mutex> lock(mutex_);
  map_.reset();
}

bool MapCache::needsRegion(const core::Vector3& position_m, double refresh_distance_m) const {
  std::lock_guard<std::mutex> lock(mutex_);
  if (!map_) return true;
  return (position_m - region_center_m_).head<2>().norm() >= refresh_distance_m;
}

}  // namespace dkff_localization
