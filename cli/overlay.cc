#include "cli/overlay.h"

#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>

#include "framework/util/errors.h"

namespace hemiface::cli {

void DrawLandmarks(cv::Mat* image, const Points& points, const LandmarkScheme& scheme) {
  std::vector<cv::Scalar> colour(static_cast<size_t>(points.rows()), cv::Scalar(160, 160, 160));
  for (const MirrorPair& p : scheme.pairs) {
    colour[static_cast<size_t>(p.left)] = cv::Scalar(255, 120, 0);   // subject's left: blue (BGR)
    colour[static_cast<size_t>(p.right)] = cv::Scalar(0, 140, 255);  // subject's right: orange
  }
  for (int m : scheme.midline) colour[static_cast<size_t>(m)] = cv::Scalar(0, 200, 0);
  const double size = std::max(2.0, (points.colwise().maxCoeff() - points.colwise().minCoeff()).maxCoeff());
  const int radius = std::max(1, static_cast<int>(std::lround(size / 80)));
  for (Eigen::Index i = 0; i < points.rows(); ++i)
    cv::circle(*image, cv::Point2d(points(i, 0), points(i, 1)), radius, colour[static_cast<size_t>(i)], cv::FILLED, cv::LINE_AA);
}

void FindMeasureColumn(const std::vector<std::vector<std::string>>& measure_columns, const std::string& name, int* measure,
                       int* column) {
  *measure = *column = -1;
  for (size_t k = 0; k < measure_columns.size(); ++k)
    for (size_t c = 0; c < measure_columns[k].size(); ++c)
      if (measure_columns[k][c] == name) {
        *measure = static_cast<int>(k);
        *column = static_cast<int>(c);
      }
}

OverlayWriter::OverlayWriter(const std::string& path, double fps, const LandmarkScheme& scheme,
                             const std::vector<std::vector<std::string>>& measure_columns)
    : path_(path), fps_(fps > 0 ? fps : 25.0), scheme_(scheme) {
  FindMeasureColumn(measure_columns, "procrustes_asym", &measure_, &column_);
}

void OverlayWriter::Consume(const Frame& frame, const TrackResult& track, const std::vector<MeasureResult>& measures) {
  if (frame.image.empty()) return;  // a frame that could not be decoded has nothing to show
  if (!writer_) {
    writer_ = OpenVideoFileWriter(path_, kVideoApiFfmpeg, VideoFourcc('m', 'p', '4', 'v'), fps_, frame.image.size());
    if (!writer_) throw Error(ErrorKind::kOutput, "cannot write the overlay video '" + path_ + "'");
  }
  cv::Mat canvas = frame.image.clone();
  std::string text;
  if (track.success) {
    DrawLandmarks(&canvas, track.landmarks.points, scheme_);
    if (measure_ >= 0 && measures[static_cast<size_t>(measure_)].valid) {
      char buffer[64];
      std::snprintf(buffer, sizeof(buffer), "asymmetry %.4f", measures[static_cast<size_t>(measure_)].values[static_cast<size_t>(column_)]);
      text = buffer;
    }
  } else {
    text = "no face: " + track.message;
  }
  const double scale = std::max(0.4, canvas.rows / 600.0);
  const cv::Point origin(8, static_cast<int>(24 * scale));
  cv::putText(canvas, text, origin, cv::FONT_HERSHEY_SIMPLEX, 0.7 * scale, cv::Scalar(0, 0, 0), 4, cv::LINE_AA);
  cv::putText(canvas, text, origin, cv::FONT_HERSHEY_SIMPLEX, 0.7 * scale, cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  writer_->Write(canvas);
  ++frames_;
}

void OverlayWriter::Close() {
  if (writer_) writer_->Close();
  if (frames_ == 0) throw Error(ErrorKind::kOutput, "the overlay video '" + path_ + "' has no frame (no decodable image)");
}

}  // namespace hemiface::cli
