// Runs the lane-marking detector over image files and reports the CPU time per frame (thread CPU time, one
// core) as min / median / max, optionally writing the detections as CSV for the quality evaluation.
//   detector_benchmark --camera camera.yml [--repeat N] [--csv detections.csv] [--params detector.yml] img...
// camera.yml (cv::FileStorage): K, D, R, P matrices and `rectify` (0/1), as scripts/benchmark_detector writes.
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "dkff_localization/detector/lane_marking_detector.h"

using dkff_localization::detector::CameraGeometry;
using dkff_localization::detector::DetectorParams;
using dkff_localization::detector::LaneMarkingDetector;

namespace {

double threadCpuSeconds() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return ts.tv_sec + 1e-9 * ts.tv_nsec;
}

constexpr const char* kUsage =
    "usage: detector_benchmark --camera camera.yml [--repeat N] [--csv out.csv] [--params p.yml] image...\n"
    "CPU per frame of the lane-marking detector on one thread (scripts/benchmark_detector drives it).\n";

int usage() {
  std::cerr << kUsage;
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  std::string camera_file, csv_file, params_file;
  int repeat = 3;
  std::vector<std::string> images;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::cout << kUsage;
      return 0;
    }
    if ((a == "--camera" || a == "--csv" || a == "--repeat" || a == "--params") && i + 1 >= argc) return usage();
    if (a == "--camera") {
      camera_file = argv[++i];
    } else if (a == "--csv") {
      csv_file = argv[++i];
    } else if (a == "--params") {
      params_file = argv[++i];
    } else if (a == "--repeat") {
      repeat = std::max(1, std::atoi(argv[++i]));
    } else {
      images.push_back(a);
    }
  }
  if (camera_file.empty() || images.empty()) return usage();
  cv::setNumThreads(1);  // one core, as the target says
  CameraGeometry cam;
  DetectorParams params;
  try {
    cv::FileStorage fs(camera_file, cv::FileStorage::READ);
    if (!fs.isOpened()) throw std::runtime_error("cannot open " + camera_file);
    cv::Mat K, D, R, P;
    fs["K"] >> K;
    fs["D"] >> D;
    fs["R"] >> R;
    fs["P"] >> P;
    cam.rectify = static_cast<int>(fs["rectify"]) != 0;
    cam.K = cv::Matx33d(K);
    cam.R = cv::Matx33d(R);
    cam.P = cv::Matx34d(P);
    cam.D = D;
    if (!params_file.empty()) {
      cv::FileStorage ps(params_file, cv::FileStorage::READ);
      if (!ps.isOpened()) throw std::runtime_error("cannot open " + params_file);
      if (!ps["roi_top_fraction"].empty()) params.roi_top_fraction = ps["roi_top_fraction"];
      if (!ps["max_marking_width"].empty()) params.max_marking_width_px = ps["max_marking_width"];
      if (!ps["min_contrast"].empty()) params.min_contrast = ps["min_contrast"];
      if (!ps["max_marking_height"].empty()) params.max_marking_height_px = ps["max_marking_height"];
      if (!ps["min_length"].empty()) params.min_length_px = ps["min_length"];
      if (!ps["min_relative_contrast"].empty()) params.min_relative_contrast = ps["min_relative_contrast"];
      if (!ps["camera_height"].empty()) params.camera_height_m = ps["camera_height"];
      if (!ps["camera_pitch"].empty()) params.camera_pitch_rad = ps["camera_pitch"];
      if (!ps["min_paint_width"].empty()) params.min_paint_width_m = ps["min_paint_width"];
      if (!ps["max_paint_width"].empty()) params.max_paint_width_m = ps["max_paint_width"];
      if (!ps["paint_width_factor"].empty()) params.paint_width_factor = ps["paint_width_factor"];
      if (!ps["paint_width_blur"].empty()) params.paint_width_blur_px = ps["paint_width_blur"];
      if (!ps["max_width_change"].empty()) params.max_width_change = ps["max_width_change"];
      params.validate();
    }
  } catch (const std::exception& e) {
    std::cerr << "detector_benchmark: " << e.what() << "\n";
    return 1;
  }
  LaneMarkingDetector detector(params);
  std::ofstream csv;
  if (!csv_file.empty()) {
    csv.open(csv_file);
    csv << "frame,rho,gamma,u0,v0,u1,v1,c_rr,c_rg,c_gg\n";
    csv.precision(10);
  }
  std::vector<double> per_frame_ms;
  long rejected_width = 0, rejected_change = 0;
  for (std::size_t f = 0; f < images.size(); ++f) {
    const cv::Mat img = cv::imread(images[f], cv::IMREAD_UNCHANGED);
    if (img.empty()) {
      std::cerr << "detector_benchmark: cannot read " << images[f] << "\n";
      return 1;
    }
    std::vector<dkff_localization::detector::DetectedLine> lines;
    double best = 1e300;
    dkff_localization::detector::DetectorStats stats;
    for (int r = 0; r < repeat; ++r) {
      const double t0 = threadCpuSeconds();
      lines = detector.detect(img, cam, &stats);
      best = std::min(best, threadCpuSeconds() - t0);
    }
    rejected_width += stats.rejected_width;
    rejected_change += stats.rejected_width_change;
    per_frame_ms.push_back(1e3 * best);
    if (csv.is_open()) {
      for (const auto& l : lines) {
        csv << f << "," << l.rho_px << "," << l.gamma_rad << "," << l.endpoints_px[0] << "," << l.endpoints_px[1]
            << "," << l.endpoints_px[2] << "," << l.endpoints_px[3] << "," << l.covariance(0, 0) << ","
            << l.covariance(0, 1) << "," << l.covariance(1, 1) << "\n";
      }
    }
  }
  std::vector<double> sorted = per_frame_ms;
  std::sort(sorted.begin(), sorted.end());
  const double median = sorted[sorted.size() / 2];
  std::printf("frames %zu  CPU per frame [ms]: min %.2f  median %.2f  max %.2f  -> %.0f Hz at the median\n",
              sorted.size(), sorted.front(), median, sorted.back(), 1e3 / median);
  std::printf("segments rejected by paint width %ld\n", rejected_width);
  std::printf("segments rejected by width change %ld\n", rejected_change);
  return 0;
}
