// The lane-marking detector's image part: top-hat, paint runs, chains; line_fit.cpp does the geometry.
#include "dkff_localization/detector/lane_marking_detector.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "dkff_localization/detector/line_fit.h"
#include "dkff_localization/detector/paint_width.h"

namespace dkff_localization {
namespace detector {

namespace {

// A run is cut by a cap when it is narrower than the width fitted along its chain by more than this (run widths
// are whole pixels and the threshold makes the edges jitter by about a pixel).
constexpr double kCapTolerancePx = 2.0, kCapToleranceFraction = 0.1;

void require(bool ok, const std::string& field, const std::string& problem) {
  if (!ok) throw std::invalid_argument(field + ": " + problem);
}

/// A chain of run centres: one per row of the (possibly transposed) mask, in row order.
struct Chain {
  std::vector<cv::Point2d> raw;  ///< input-image pixels
  std::vector<float> widths;     ///< [px] run lengths
  int last_row = 0;
  int last_start = 0, last_end = 0;  ///< run [start, end) in the last row
  bool open = true;
};

/// A straight piece: rectified points with their input-image counterparts, and its fit.
struct Piece {
  std::vector<cv::Point2d> rect, raw;
  std::vector<cv::Point2d> tips;  ///< rectified outermost centres of end-cap runs left out of the fit (trimCaps)
  LineFit fit;
  double width_px = 0.0;  ///< mean paint run length (the stripe's width along the run axis)
  bool alive = true;
};

/// Paint is brighter than the asphalt on both sides of it, at about its own width: the darkest level of each side
/// (from kSideGapPx beyond the run's edge, past the blur, over the run's width) is a background, and the run's
/// peak must stand out against the brighter of the two. The opening's background is the darkest level within the
/// whole element instead, so asphalt lit between a shadow and a thin dark line near it (a crack, a distant
/// shadow's rim, a vehicle's contact shadow) passed it: beyond the thin line is the same lit asphalt. The darkest
/// level, not a median: a side may hold another marking (a double line, a crossing stop line).
constexpr int kSideGapPx = 2;

/// The darkest level of g[c0, c1) clipped to [0, cols); 0 (dark) when nothing of it is in the image.
int darkest(const uint8_t* g, int cols, int c0, int c1) {
  c0 = std::max(c0, 0);
  c1 = std::min(c1, cols);
  int level = 255;
  for (int c = c0; c < c1; ++c) level = std::min(level, static_cast<int>(g[c]));
  return c0 < c1 ? level : 0;
}

bool brighterThanBothSides(const uint8_t* g, int cols, int start, int end, bool vertical, const DetectorParams& p) {
  const int side = std::max(end - start, 3);
  int peak = 0;
  for (int c = start; c < end; ++c) peak = std::max(peak, static_cast<int>(g[c]));
  int above = darkest(g, cols, start - kSideGapPx - side, start - kSideGapPx);
  const int below = darkest(g, cols, end + kSideGapPx, end + kSideGapPx + side);
  // A vertical run (a horizontal stripe) just below a vehicle's bottom edge: the thin dark line above it is the
  // vehicle's contact shadow and above that is the vehicle, not asphalt. The level beyond the thin line (over
  // twice the width) stands for that side when it is brighter. Only above: vehicles stand on the road, so in
  // the image they rise above their bottom edge; beside a marking's sides (the row pass) they would hide paint.
  if (vertical) above = std::max(above, darkest(g, cols, start - kSideGapPx - 3 * side, start - kSideGapPx - side));
  const int background = std::max(above, below);
  return peak - background > std::max(p.min_contrast, p.min_relative_contrast * background);
}

/// Paint runs of each row of `tophat` where `mask` is set, linked into chains. `transposed`: the row index is
/// the image column (the vertical pass), the run axis the image row. `offset` adds the ROI's first image row.
void extractChains(const cv::Mat& image, const cv::Mat& tophat, const cv::Mat& mask, bool transposed, int offset,
                   const DetectorParams& p, std::vector<std::vector<cv::Point2d>>& out,
                   std::vector<std::vector<float>>& out_widths) {
  std::vector<Chain> chains;
  std::vector<int> active;  // indices of open chains
  struct Run {
    int start, end;
    double center;
    int chain = -1, overlaps = 0;
  };
  std::vector<Run> runs;
  const int max_run = transposed ? p.max_marking_height_px : p.max_marking_width_px;
  for (int r = 0; r < mask.rows; ++r) {
    const uint8_t* m = mask.ptr<uint8_t>(r);
    const uint8_t* t = tophat.ptr<uint8_t>(r);
    const uint8_t* g = image.ptr<uint8_t>(r);
    runs.clear();
    for (int c = 0; c < mask.cols;) {
      if (!m[c]) {
        ++c;
        continue;
      }
      const int start = c;
      double w = 0.0, wc = 0.0;
      while (c < mask.cols && m[c]) {
        w += t[c];
        wc += t[c] * static_cast<double>(c);
        ++c;
      }
      const int len = c - start;
      // A run cut by the image (ROI) border has a biased centre: the marking's end cap, not its middle.
      const bool cut = start == 0 || c == mask.cols;
      if (len >= p.min_run_px && len <= max_run && w > 0.0 && !cut &&
          brighterThanBothSides(g, mask.cols, start, c, transposed, p)) {
        runs.push_back({start, c, wc / w});
      }
    }
    // A chain continues with a run only when they overlap one to one; splits and joins start new chains.
    std::vector<int> chain_overlaps(active.size(), 0);
    for (auto& run : runs) {
      for (std::size_t k = 0; k < active.size(); ++k) {
        const Chain& ch = chains[active[k]];
        if (run.start <= ch.last_end && run.end >= ch.last_start) {
          ++run.overlaps;
          ++chain_overlaps[k];
          run.chain = static_cast<int>(k);
        }
      }
    }
    std::vector<bool> extended(active.size(), false);
    std::vector<int> next_active;
    for (auto& run : runs) {
      const cv::Point2d pt = transposed ? cv::Point2d(r, run.center + offset) : cv::Point2d(run.center, r + offset);
      if (run.overlaps == 1 && chain_overlaps[run.chain] == 1) {
        Chain& ch = chains[active[run.chain]];
        ch.raw.push_back(pt);
        ch.widths.push_back(static_cast<float>(run.end - run.start));
        ch.last_row = r;
        ch.last_start = run.start;
        ch.last_end = run.end;
        extended[run.chain] = true;
        next_active.push_back(active[run.chain]);
      } else {
        if (run.overlaps > 0) {  // a join or split: the chains involved end here
          for (std::size_t k = 0; k < active.size(); ++k) {
            const Chain& ch = chains[active[k]];
            if (run.start <= ch.last_end && run.end >= ch.last_start) chains[active[k]].open = false;
          }
        }
        Chain ch;
        ch.raw.push_back(pt);
        ch.widths.push_back(static_cast<float>(run.end - run.start));
        ch.last_row = r;
        ch.last_start = run.start;
        ch.last_end = run.end;
        chains.push_back(std::move(ch));
        next_active.push_back(static_cast<int>(chains.size()) - 1);
      }
    }
    for (std::size_t k = 0; k < active.size(); ++k) {
      Chain& ch = chains[active[k]];
      if (!extended[k] && ch.open && r - ch.last_row <= p.max_gap_rows && chain_overlaps[k] == 0) {
        next_active.push_back(active[k]);  // a short gap (noise, a thin shadow edge)
      }
    }
    active.clear();
    for (int a : next_active) {
      if (chains[a].open) active.push_back(a);
    }
  }
  for (auto& ch : chains) {
    if (static_cast<int>(ch.raw.size()) >= p.min_points) {
      out.push_back(std::move(ch.raw));
      out_widths.push_back(std::move(ch.widths));
    }
  }
}

/// Runs at the ends of a chain that an end cap (or an occluder's edge) cuts short: only [front, back) are whole
/// cross-sections of the marking. A stripe's edges are straight, so on a straight stretch its run width is
/// affine in the row (1/depth is); fitted over the middle half of the chain, runs at either end narrower than the
/// fit by more than kCapTolerance are cut by a cap not parallel to the run axis, and their centres slide towards
/// the cap's corner (up to half the width off the centre line, the "spur" of an obliquely cut dash).
void trimCaps(const std::vector<cv::Point2d>& raw, const std::vector<float>& widths, bool transposed, int& front,
              int& back) {
  const int n = static_cast<int>(raw.size());
  front = 0;
  back = n;
  if (n < 8) return;
  double s1 = 0, sr = 0, sw = 0, srr = 0, srw = 0;
  for (int i = n / 4; i < n - n / 4; ++i) {
    const double r = transposed ? raw[i].x : raw[i].y, w = widths[i];
    s1 += 1;
    sr += r;
    sw += w;
    srr += r * r;
    srw += r * w;
  }
  const double det = s1 * srr - sr * sr;
  const double slope = det > 1e-9 ? (s1 * srw - sr * sw) / det : 0.0, offset = (sw - slope * sr) / s1;
  auto cut = [&](int i) {
    const double expected = offset + slope * (transposed ? raw[i].x : raw[i].y);
    return widths[i] < expected - std::max(kCapTolerancePx, kCapToleranceFraction * expected);
  };
  while (front < n / 4 && cut(front)) ++front;
  while (back > n - n / 4 && cut(back - 1)) --back;
}

/// The piece's ends moved out to its caps: a cap runs from the last whole run's corner to the tip (the outermost
/// cut run's centre lies near it), and the centre line ends half way between them along the line.
void extendToTips(Piece& piece) {
  LineFit& f = piece.fit;
  for (const auto& tip : piece.tips) {
    const double t = (tip - f.centroid).dot(f.direction);
    if (t > f.t_max) f.t_max = 0.5 * (f.t_max + t);
    if (t < f.t_min) f.t_min = 0.5 * (f.t_min + t);
  }
}

/// Whether pieces a and b lie on one line with a small gap between them.
bool collinear(const Piece& a, const Piece& b, const DetectorParams& p) {
  if (std::abs(a.fit.direction.dot(b.fit.direction)) < std::cos(p.merge_angle_rad)) return false;
  const cv::Point2d b0 = b.fit.at(b.fit.t_min), b1 = b.fit.at(b.fit.t_max);
  const cv::Point2d a0 = a.fit.at(a.fit.t_min), a1 = a.fit.at(a.fit.t_max);
  if (std::abs(a.fit.distance(b0)) > p.merge_distance_px || std::abs(a.fit.distance(b1)) > p.merge_distance_px ||
      std::abs(b.fit.distance(a0)) > p.merge_distance_px || std::abs(b.fit.distance(a1)) > p.merge_distance_px) {
    return false;
  }
  const double s0 = (b0 - a.fit.centroid).dot(a.fit.direction), s1 = (b1 - a.fit.centroid).dot(a.fit.direction);
  const double lo = std::min(s0, s1), hi = std::max(s0, s1);
  const double gap = std::max(lo - a.fit.t_max, a.fit.t_min - hi);
  return gap <= p.merge_gap_px;
}

void mergePieces(std::vector<Piece>& pieces, const DetectorParams& p) {
  bool merged = true;
  while (merged) {
    merged = false;
    for (std::size_t i = 0; i < pieces.size() && !merged; ++i) {
      if (!pieces[i].alive) continue;
      for (std::size_t j = i + 1; j < pieces.size() && !merged; ++j) {
        if (!pieces[j].alive || !collinear(pieces[i], pieces[j], p)) continue;
        std::vector<cv::Point2d> rect = pieces[i].rect, raw = pieces[i].raw;
        rect.insert(rect.end(), pieces[j].rect.begin(), pieces[j].rect.end());
        raw.insert(raw.end(), pieces[j].raw.begin(), pieces[j].raw.end());
        const LineFit f = fitLine(rect, 0, static_cast<int>(rect.size()));
        if (f.n == 0 || f.max_residual > p.split_tolerance_px) continue;  // not one straight marking
        const double ni = pieces[i].fit.n, nj = pieces[j].fit.n;
        pieces[i].width_px = (ni * pieces[i].width_px + nj * pieces[j].width_px) / (ni + nj);
        pieces[i].rect = std::move(rect);
        pieces[i].raw = std::move(raw);
        pieces[i].fit = f;
        pieces[i].tips.insert(pieces[i].tips.end(), pieces[j].tips.begin(), pieces[j].tips.end());
        extendToTips(pieces[i]);
        pieces[j].alive = false;
        merged = true;
      }
    }
  }
}

double segmentDistance(const cv::Point2d& p, const LineFit& f) {
  const double t = std::clamp((p - f.centroid).dot(f.direction), f.t_min, f.t_max);
  return cv::norm(p - f.at(t));
}

/// Drops the spurs of a marking: a shorter piece at another angle that lies inside the paint of a longer one
/// (the centres of a stripe's end cap, cut obliquely, bend away from its centre line).
void dropSpurs(std::vector<Piece>& pieces, const DetectorParams& p) {
  for (std::size_t j = 0; j < pieces.size(); ++j) {
    if (!pieces[j].alive) continue;
    const LineFit& s = pieces[j].fit;
    for (std::size_t i = 0; i < pieces.size(); ++i) {
      const LineFit& l = pieces[i].fit;
      if (i == j || !pieces[i].alive || l.length() <= s.length()) continue;
      if (std::abs(l.direction.dot(s.direction)) >= std::cos(p.merge_angle_rad)) continue;  // parallel: two lines
      const double reach = 0.5 * pieces[i].width_px + 1.0;
      if (segmentDistance(s.at(s.t_min), l) <= reach && segmentDistance(s.at(s.t_max), l) <= reach) {
        pieces[j].alive = false;
        break;
      }
    }
  }
}

}  // namespace

void DetectorParams::validate() const {
  require(roi_top_fraction >= 0.0 && roi_top_fraction < 1.0, "roi_top_fraction", "must be in [0, 1)");
  require(roi_bottom_fraction > roi_top_fraction && roi_bottom_fraction <= 1.0, "roi_bottom_fraction",
          "must be in (roi_top_fraction, 1]");
  require(max_marking_width_px >= 3 && max_marking_width_px <= 1001, "max_marking_width_px", "must be in [3, 1001]");
  require(std::isfinite(min_contrast) && min_contrast >= 0.0 && min_contrast < 255.0, "min_contrast",
          "must be in [0, 255)");
  require(std::isfinite(min_relative_contrast) && min_relative_contrast >= 0.0, "min_relative_contrast",
          "must be >= 0");
  require(max_marking_height_px >= 3 && max_marking_height_px <= 1001, "max_marking_height_px", "must be in [3, 1001]");
  require(min_run_px >= 1 && min_run_px <= std::min(max_marking_width_px, max_marking_height_px), "min_run_px",
          "must be in [1, min(max_marking_width_px, max_marking_height_px)]");
  require(max_gap_rows >= 0, "max_gap_rows", "must be >= 0");
  require(std::isfinite(split_tolerance_px) && split_tolerance_px > 0.0, "split_tolerance_px", "must be > 0");
  require(std::isfinite(min_length_px) && min_length_px > 0.0, "min_length_px", "must be > 0");
  require(min_points >= 3, "min_points", "must be >= 3");
  require(std::isfinite(merge_angle_rad) && merge_angle_rad >= 0.0 && merge_angle_rad < M_PI / 2, "merge_angle_rad",
          "must be in [0, pi/2)");
  require(std::isfinite(merge_distance_px) && merge_distance_px >= 0.0, "merge_distance_px", "must be >= 0");
  require(std::isfinite(merge_gap_px) && merge_gap_px >= 0.0, "merge_gap_px", "must be >= 0");
  require(std::isfinite(min_pixel_stddev_px) && min_pixel_stddev_px > 0.0, "min_pixel_stddev_px", "must be > 0");
  require(std::isfinite(residual_scale) && residual_scale > 0.0, "residual_scale", "must be > 0");
  require(std::isfinite(min_endpoint_stddev_px) && min_endpoint_stddev_px >= 0.0, "min_endpoint_stddev_px",
          "must be >= 0");
  require(max_lines >= 1, "max_lines", "must be >= 1");
  require(std::isfinite(camera_height_m) && camera_height_m >= 0.0, "camera_height_m", "must be >= 0 (0: off)");
  require(std::isfinite(camera_pitch_rad) && std::abs(camera_pitch_rad) < 1.5, "camera_pitch_rad",
          "must be in (-1.5, 1.5)");
  require(std::isfinite(min_paint_width_m) && min_paint_width_m > 0.0, "min_paint_width_m", "must be > 0");
  require(std::isfinite(max_paint_width_m) && max_paint_width_m >= min_paint_width_m, "max_paint_width_m",
          "must be >= min_paint_width_m");
  require(std::isfinite(paint_width_factor) && paint_width_factor >= 1.0, "paint_width_factor", "must be >= 1");
  require(std::isfinite(paint_width_blur_px) && paint_width_blur_px >= 0.0, "paint_width_blur_px", "must be >= 0");
  require(std::isfinite(max_width_change) && max_width_change >= 0.0, "max_width_change", "must be >= 0");
}

LaneMarkingDetector::LaneMarkingDetector(const DetectorParams& params) : params_(params) { params_.validate(); }

void LaneMarkingDetector::roiRows(int rows, int& top, int& bottom) const {
  top = std::clamp(static_cast<int>(std::lround(params_.roi_top_fraction * rows)), 0, rows);
  bottom = std::clamp(static_cast<int>(std::lround(params_.roi_bottom_fraction * rows)), top, rows);
}

std::vector<DetectedLine> LaneMarkingDetector::detect(const cv::Mat& image, const CameraGeometry& camera,
                                                      DetectorStats* stats) const {
  if (stats) *stats = DetectorStats();
  if (image.empty()) throw DetectorInputError("empty image");
  if (image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3 && image.channels() != 4)) {
    throw DetectorInputError("unsupported image type " + std::to_string(image.type()) +
                             ": expected 8-bit grey, BGR or BGRA");
  }
  const DetectorParams& p = params_;
  cv::Mat grey;
  if (image.channels() == 1) {
    grey = image;
  } else {
    cv::cvtColor(image, grey, image.channels() == 3 ? cv::COLOR_BGR2GRAY : cv::COLOR_BGRA2GRAY);
  }
  int top, bottom;
  roiRows(grey.rows, top, bottom);
  std::vector<DetectedLine> result;
  if (bottom - top < 3) return result;
  const cv::Mat roi = grey.rowRange(top, bottom);

  std::vector<std::vector<cv::Point2d>> chains_rows, chains_cols;
  std::vector<std::vector<float>> widths_rows, widths_cols;
  for (int pass = 0; pass < 2; ++pass) {
    // pass 0: 1 x K element (markings along the columns); pass 1: K x 1 (stop lines, along the rows).
    const cv::Size k = pass == 0 ? cv::Size(p.max_marking_width_px, 1) : cv::Size(1, p.max_marking_height_px);
    cv::Mat eroded, opened, tophat, threshold, mask;
    const cv::Mat element = cv::getStructuringElement(cv::MORPH_RECT, k);
    cv::erode(roi, eroded, element);
    cv::dilate(eroded, opened, element);  // the opening
    cv::subtract(roi, opened, tophat);
    // Relative to the darkest background around (the erosion), not to the opening: next to a shadow edge the
    // opening takes the sunlit side's level, and paint in the shade would fall below the threshold.
    eroded.convertTo(threshold, CV_8U, p.min_relative_contrast);
    cv::max(threshold, cv::Scalar(p.min_contrast), threshold);
    cv::compare(tophat, threshold, mask, cv::CMP_GT);
    if (pass == 0) {
      extractChains(roi, tophat, mask, false, top, p, chains_rows, widths_rows);
    } else {
      cv::Mat roi_t, tophat_t, mask_t;
      cv::transpose(roi, roi_t);
      cv::transpose(tophat, tophat_t);
      cv::transpose(mask, mask_t);
      extractChains(roi_t, tophat_t, mask_t, true, top, p, chains_cols, widths_cols);
    }
  }

  const cv::Point2d pp(camera.P(0, 2), camera.P(1, 2));
  std::vector<Piece> pieces;
  for (int pass = 0; pass < 2; ++pass) {
    auto& chains = pass == 0 ? chains_rows : chains_cols;
    auto& widths = pass == 0 ? widths_rows : widths_cols;
    for (std::size_t c = 0; c < chains.size(); ++c) {
      const std::vector<cv::Point2d>& raw = chains[c];
      std::vector<cv::Point2d> rect = raw;
      if (camera.rectify) {
        cv::Mat P(camera.P), K(camera.K), R(camera.R);
        cv::undistortPoints(raw, rect, K, camera.D, R, P);
      }
      int front, back;
      trimCaps(raw, widths[c], pass == 1, front, back);
      std::vector<std::pair<int, int>> spans;
      splitStraight(rect, front, back, p.split_tolerance_px, p.min_points, spans);
      for (const auto& [b, e] : spans) {
        Piece piece;
        piece.fit = fitLine(rect, b, e);
        if (piece.fit.n == 0) continue;
        if (b == front && front > 0) piece.tips.push_back(rect.front());
        if (e == back && back < static_cast<int>(rect.size())) piece.tips.push_back(rect.back());
        extendToTips(piece);
        // Each pass keeps its own orientations, so that a diagonal marking is reported once: the one whose
        // element is longer against the run it cuts through a stripe at this angle (w / |dir.y| along the rows,
        // w / |dir.x| along the columns). Near its element's length a run's opening rises into the paint and the
        // run breaks into halves whose centres are off the centre line.
        const bool steep = std::abs(piece.fit.direction.y) * p.max_marking_width_px >=
                           std::abs(piece.fit.direction.x) * p.max_marking_height_px;
        if (steep != (pass == 0)) continue;
        piece.rect.assign(rect.begin() + b, rect.begin() + e);
        piece.raw.assign(raw.begin() + b, raw.begin() + e);
        for (int k = b; k < e; ++k) piece.width_px += widths[c][k] / (e - b);
        const std::size_t mid = piece.raw.size() / 2;
        if (!paintWidthPlausible(piece.raw[mid], piece.width_px, pass == 1, piece.rect[mid], piece.fit.direction,
                                 camera, p)) {
          if (stats && piece.fit.length() >= p.min_length_px) ++stats->rejected_width;
          continue;
        }
        // Paint keeps its width along its length; a wedge of lit asphalt, or a dash's cap tip, narrows.
        if (paintWidthChange(raw, rect, widths[c], b, e, pass == 1, piece.fit.direction, camera, p) >
            p.max_width_change) {
          if (stats && piece.fit.length() >= p.min_length_px) ++stats->rejected_width_change;
          continue;
        }
        pieces.push_back(std::move(piece));
      }
    }
  }
  std::sort(pieces.begin(), pieces.end(),
            [](const Piece& a, const Piece& b) { return a.fit.length() > b.fit.length(); });
  mergePieces(pieces, p);
  dropSpurs(pieces, p);

  for (const auto& piece : pieces) {
    if (!piece.alive || piece.fit.n < p.min_points || piece.fit.length() < p.min_length_px) continue;
    const LineFit& f = piece.fit;
    DetectedLine line;
    const cv::Point2d a = f.at(f.t_min), b = f.at(f.t_max);
    hesseFromPoints(a, b, pp, line.rho_px, line.gamma_rad);
    line.residual_stddev_px = std::sqrt(f.residual_var);
    const double sigma = std::max(line.residual_stddev_px, p.min_pixel_stddev_px) * p.residual_scale;
    line.covariance = hesseCovariance(f, f.t_min, f.t_max, sigma, pp, p.min_endpoint_stddev_px);
    line.endpoints_px = cv::Vec4d(a.x, a.y, b.x, b.y);
    // Input-image endpoints: the raw centres at the extremes along the fitted line.
    std::size_t i0 = 0, i1 = 0;
    for (std::size_t i = 0; i < piece.rect.size(); ++i) {
      const double t = (piece.rect[i] - f.centroid).dot(f.direction);
      if (t < (piece.rect[i0] - f.centroid).dot(f.direction)) i0 = i;
      if (t > (piece.rect[i1] - f.centroid).dot(f.direction)) i1 = i;
    }
    line.raw_endpoints_px = cv::Vec4d(piece.raw[i0].x, piece.raw[i0].y, piece.raw[i1].x, piece.raw[i1].y);
    line.points = f.n;
    result.push_back(line);
    if (static_cast<int>(result.size()) >= p.max_lines) break;
  }
  return result;
}

cv::Mat LaneMarkingDetector::drawDetections(const cv::Mat& image, const std::vector<DetectedLine>& lines,
                                            int roi_top_row, int roi_bottom_row) {
  cv::Mat out;
  if (image.channels() == 1) {
    cv::cvtColor(image, out, cv::COLOR_GRAY2BGR);
  } else if (image.channels() == 4) {
    cv::cvtColor(image, out, cv::COLOR_BGRA2BGR);
  } else {
    out = image.clone();
  }
  const cv::Scalar roi_colour(255, 160, 0), line_colour(0, 255, 0), end_colour(0, 0, 255);
  cv::line(out, cv::Point(0, roi_top_row), cv::Point(out.cols - 1, roi_top_row), roi_colour, 1);
  cv::line(out, cv::Point(0, roi_bottom_row - 1), cv::Point(out.cols - 1, roi_bottom_row - 1), roi_colour, 1);
  for (const auto& l : lines) {
    const cv::Point a(cvRound(l.raw_endpoints_px[0]), cvRound(l.raw_endpoints_px[1]));
    const cv::Point b(cvRound(l.raw_endpoints_px[2]), cvRound(l.raw_endpoints_px[3]));
    cv::line(out, a, b, line_colour, 2, cv::LINE_AA);
    cv::circle(out, a, 3, end_colour, -1);
    cv::circle(out, b, 3, end_colour, -1);
  }
  cv::putText(out, std::to_string(lines.size()) + " lines", cv::Point(10, 25), cv::FONT_HERSHEY_SIMPLEX, 0.7,
              line_colour, 2);
  return out;
}

}  // namespace detector
}  // namespace dkff_localization
