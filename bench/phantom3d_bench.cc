// hemiface_phantom3d_bench [PHOTO [LANDMARKS.pts]] [--frames N] [--write-frames DIR] [--write-strip FILE.png]
//
// The 3-D phantom's renderer (framework/phantom/phantom_3d.h) on one photo (default: the Grace Hopper
// photo of python-matplotlib-data, 512 x 600, with the dlib tracker's landmarks unless a .pts
// file is given): the fit to the photo, then N frames (default 200) sweeping yaw -30..30 deg,
// pitch +-15 deg and a one-sided smile, timed one thread, against the 2-D phantom's renderer
// (a landmark-driven warp, framework/phantom/phantom_2d.h) on the same photo in the same run. Prints the
// machine, frames per second of both and their ratio. --write-frames: PNGs of the frames at
// yaw 0, 20 and 30 deg (neutral) and a left smile at 20 deg, with the ground-truth landmarks
// drawn on copies (*_landmarks.png). --write-strip: the photo and the frames at yaw 0, 20 and
// 30 deg and the left smile at 20 deg, each cropped to the head and 180 px high, side by side
// (the picture of docs/phantom.md and docs/phantom3d.md, docs/images/phantom3d.png). Asserts nothing.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>
#include <vector>

#include "backends/builtin_trackers.h"
#include "bench/machine.h"
#include "framework/io/pts_io.h"
#include "framework/phantom/phantom_2d.h"
#include "framework/phantom/phantom_3d.h"
#include "framework/util/errors.h"

namespace {

using Clock = std::chrono::steady_clock;
using namespace hemiface;
constexpr double kDeg = 3.14159265358979323846 / 180.0;

Points DlibLandmarks(const cv::Mat& image) {
  const TrackResult result = TrackPhoto("dlib", image);
  if (!result.success) throw Error(ErrorKind::kData, "the dlib tracker found no face in the photo: " + result.message);
  return result.landmarks.points;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    std::string photo_path = "/usr/share/matplotlib/mpl-data/sample_data/grace_hopper.jpg", pts, write_dir, strip_path;
    int frames = 200;
    std::vector<std::string> positional;
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      if (a == "--frames" && i + 1 < argc) {
        frames = std::max(1, std::atoi(argv[++i]));
      } else if (a == "--write-frames" && i + 1 < argc) {
        write_dir = argv[++i];
      } else if (a == "--write-strip" && i + 1 < argc) {
        strip_path = argv[++i];
      } else if (!a.empty() && a[0] == '-') {
        std::cerr << "usage: hemiface_phantom3d_bench [PHOTO [LANDMARKS.pts]] [--frames N] [--write-frames DIR] "
                     "[--write-strip FILE.png]\n";
        return 2;
      } else {
        positional.push_back(a);
      }
    }
    if (!positional.empty()) photo_path = positional[0];
    if (positional.size() > 1) pts = positional[1];
    const cv::Mat photo = cv::imread(photo_path, cv::IMREAD_COLOR);
    if (photo.empty()) throw Error(ErrorKind::kInput, "cannot read the photo '" + photo_path + "'");
    const Points landmarks = pts.empty() ? DlibLandmarks(photo) : ReadPts(pts, 68);
    std::cout << "machine: " << bench::CpuModel() << ", " << bench::UsableCpus() << " cpus\n";
    std::printf("photo %s (%dx%d), landmarks %s\n", photo_path.c_str(), photo.cols, photo.rows, pts.empty() ? "dlib" : pts.c_str());

    const FaceMesh3d& mesh = BuiltinFaceMesh3d();
    const auto t0 = Clock::now();
    const Phantom3dRenderer renderer(photo, landmarks, mesh, BuiltinFaceModel3d());
    const double setup_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    std::printf("fit to the photo: %.1f ms; %s\n", setup_ms, renderer.Describe().dump().c_str());

    const int smile = mesh.ExpressionIndex("mouthSmile_L");
    Eigen::VectorXd weights = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(mesh.expressions.size()));
    auto t1 = Clock::now();
    double checksum = 0;
    for (int f = 0; f < frames; ++f) {
      const double phase = static_cast<double>(f) / frames;
      const Eigen::Vector3d euler(15 * std::sin(4 * 3.14159265 * phase) * kDeg, (-30 + 60 * phase) * kDeg, 0);
      weights(smile) = 0.8 * std::sin(3.14159265 * phase);
      const Phantom3dFrame frame = renderer.Render(euler, weights);
      checksum += frame.injected_asymmetry + frame.image.at<cv::Vec3b>(photo.rows / 2, photo.cols / 2)[0];
    }
    const double render_s = std::chrono::duration<double>(Clock::now() - t1).count();

    const PhantomRenderer flat(photo, landmarks);
    PhantomScript script = ParsePhantomScript("4 smile side=left\n", "bench");
    script.fps = frames / 4.0;
    t1 = Clock::now();
    for (int f = 0; f < frames; ++f) checksum += flat.Render(PhantomStateAt(script, f)).at<cv::Vec3b>(0, 0)[0];
    const double flat_s = std::chrono::duration<double>(Clock::now() - t1).count();
    std::printf("3-D phantom: %d frames in %.2f s, %.1f fps (%.2f ms/frame)\n", frames, render_s, frames / render_s,
                1000 * render_s / frames);
    std::printf("2-D phantom (peer, same photo): %.1f fps; 3-D / 2-D time per frame: %.2f (checksum %.3f)\n",
                frames / flat_s, render_s / flat_s, checksum);

    if (!write_dir.empty()) {
      cv::Mat marked = photo.clone();
      for (int i = 0; i < 68; ++i) cv::circle(marked, cv::Point2d(landmarks(i, 0), landmarks(i, 1)), 2, cv::Scalar(0, 255, 0), cv::FILLED);
      cv::imwrite(write_dir + "/photo_landmarks.png", marked);
      struct Shot {
        const char* name;
        double yaw, smile;
      } shots[] = {{"yaw00", 0, 0}, {"yaw20", 20, 0}, {"yaw30", 30, 0}, {"yaw-30", -30, 0}, {"smile_left_yaw20", 20, 0.8}};
      for (const Shot& shot : shots) {
        weights.setZero();
        weights(smile) = shot.smile;
        const Phantom3dFrame frame = renderer.Render(Eigen::Vector3d(0, shot.yaw * kDeg, 0), weights);
        cv::imwrite(write_dir + "/" + shot.name + ".png", frame.image);
        cv::Mat marked = frame.image.clone();
        for (int i = 0; i < 68; ++i)
          cv::circle(marked, cv::Point2d(frame.landmarks(i, 0), frame.landmarks(i, 1)), 2, i < 17 ? cv::Scalar(0, 0, 255) : cv::Scalar(0, 255, 0), cv::FILLED);
        cv::imwrite(write_dir + "/" + shot.name + "_landmarks.png", marked);
        std::printf("%s: injected asymmetry %.4f, hidden landmarks %d\n", shot.name, frame.injected_asymmetry, frame.hidden_landmarks);
      }
    }
    if (!strip_path.empty()) {
      // The head's box in the photo, with room for the turn and the hat: 1.6 x the landmarks' width.
      const double width = landmarks.col(0).maxCoeff() - landmarks.col(0).minCoeff();
      const Eigen::Vector2d centre(0.5 * (landmarks.col(0).maxCoeff() + landmarks.col(0).minCoeff()),
                                   0.5 * (landmarks.col(1).maxCoeff() + landmarks.col(1).minCoeff()));
      const cv::Rect box = cv::Rect(static_cast<int>(centre.x() - 0.8 * width), static_cast<int>(centre.y() - 1.0 * width),
                                    static_cast<int>(1.6 * width), static_cast<int>(1.8 * width)) &
                           cv::Rect(0, 0, photo.cols, photo.rows);
      std::vector<cv::Mat> tiles;
      auto tile = [&](const cv::Mat& image) {
        cv::Mat resized;
        cv::resize(image(box), resized, cv::Size(static_cast<int>(180.0 * box.width / box.height), 180), 0, 0, cv::INTER_AREA);
        tiles.push_back(resized);
      };
      tile(photo);
      for (const double yaw : {0.0, 20.0, 30.0}) {
        weights.setZero();
        tile(renderer.Render(Eigen::Vector3d(0, yaw * kDeg, 0), weights).image);
      }
      weights.setZero();
      weights(smile) = 1;
      tile(renderer.Render(Eigen::Vector3d(0, 20 * kDeg, 0), weights).image);
      cv::Mat strip;
      cv::hconcat(tiles, strip);
      cv::imwrite(strip_path, strip, {cv::IMWRITE_PNG_COMPRESSION, 9});
      std::printf("wrote %s: the photo; yaw 0, 20, 30 deg; a left smile at 20 deg\n", strip_path.c_str());
    }
    return 0;
  } catch (const Error& e) {
    std::cerr << "hemiface_phantom3d_bench: " << e.what() << "\n";
    return ExitCode(e.kind());
  }
}
