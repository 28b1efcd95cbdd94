// hemiface._hemiface: the C++ side of the Python package (python/hemiface/__init__.py holds
// the Python API). measure() runs `hemiface measure` itself (cli/measure_video.h) with the
// command line the keywords make, so values, options and error messages are the CLI's; the
// GIL is released while it tracks and measures, and while a Tracker tracks.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <Python.h>

#include <atomic>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <opencv2/imgproc.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli/measure_video.h"
#include "framework/core/tracker.h"
#include "framework/geometry/landmark_scheme.h"
#include "framework/pipeline/pipeline.h"
#include "framework/util/errors.h"
#include "framework/util/version.h"
#include "measures/procrustes_asymmetry.h"

namespace py = pybind11;
using namespace pybind11::literals;

namespace hemiface::python {
namespace {

// hemiface.Error and one subclass per ErrorKind, each also a subclass of the built-in
// exception a Python user would catch for it (a usage error is a ValueError, an unreadable
// input an OSError).
struct ExceptionTypes {
  PyObject* base = nullptr;
  PyObject* usage = nullptr;
  PyObject* input = nullptr;
  PyObject* model = nullptr;
  PyObject* output = nullptr;
  PyObject* data = nullptr;
  PyObject* no_face = nullptr;
};
ExceptionTypes g_exceptions;

PyObject* NewException(py::module_& m, const char* name, PyObject* bases, const char* doc) {
  const std::string qualified = std::string("hemiface.") + name;
  PyObject* type = PyErr_NewExceptionWithDoc(qualified.c_str(), doc, bases, nullptr);
  if (!type) throw py::error_already_set();
  m.add_object(name, py::handle(type));
  return type;
}

PyObject* Bases(PyObject* a, PyObject* b) { return py::make_tuple(py::handle(a), py::handle(b)).release().ptr(); }

PyObject* ExceptionFor(ErrorKind kind) {
  switch (kind) {
    case ErrorKind::kUsage: return g_exceptions.usage;
    case ErrorKind::kInput: return g_exceptions.input;
    case ErrorKind::kModel: return g_exceptions.model;
    case ErrorKind::kOutput: return g_exceptions.output;
    case ErrorKind::kData: return g_exceptions.data;
  }
  return g_exceptions.base;
}

// Every frame's outcome kept in memory as frames.csv has it (the same columns and order), at
// full precision: landmarks NaN and measure values NaN where frames.csv leaves the field empty.
class TableSink final : public FrameSink {
 public:
  TableSink(const LandmarkScheme& scheme, const std::vector<std::vector<std::string>>& columns)
      : num_points_(scheme.num_points), x_(static_cast<size_t>(num_points_)), y_(x_.size()) {
    for (const auto& group : columns) {
      groups_.push_back(group.size());
      for (const std::string& name : group) names_.push_back(name);
    }
    values_.resize(names_.size());
  }

  void Consume(const Frame& frame, const TrackResult& track, const std::vector<MeasureResult>& measures) override {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    frame_.push_back(frame.index);
    timestamp_.push_back(frame.timestamp_s);
    success_.push_back(track.success);
    confidence_.push_back(track.success ? track.confidence : 0.0);
    message_.push_back(track.success ? std::string() : track.message);
    const bool has_points = track.success && track.landmarks.size() == num_points_;
    for (int i = 0; i < num_points_; ++i) {
      x_[static_cast<size_t>(i)].push_back(has_points ? track.landmarks.points(i, 0) : nan);
      y_[static_cast<size_t>(i)].push_back(has_points ? track.landmarks.points(i, 1) : nan);
    }
    size_t column = 0;
    for (size_t k = 0; k < groups_.size(); ++k) {
      for (size_t v = 0; v < groups_[k]; ++v, ++column) {
        const bool has = k < measures.size() && measures[k].valid && v < measures[k].values.size() &&
                         std::isfinite(measures[k].values[v]);
        values_[column].push_back(has ? measures[k].values[v] : nan);
      }
    }
  }

  // The columns of frames.csv in its order, then "message" (why a frame has no face).
  // requires: the GIL.
  py::dict ToDict() const {
    py::dict table;
    table["frame"] = py::array_t<int64_t>(static_cast<py::ssize_t>(frame_.size()), frame_.data());
    table["timestamp"] = Array(timestamp_);
    py::array_t<bool> success(static_cast<py::ssize_t>(success_.size()));
    for (size_t i = 0; i < success_.size(); ++i) success.mutable_at(static_cast<py::ssize_t>(i)) = success_[i];
    table["success"] = success;
    table["confidence"] = Array(confidence_);
    for (int i = 0; i < num_points_; ++i) table[py::str("x_" + std::to_string(i))] = Array(x_[static_cast<size_t>(i)]);
    for (int i = 0; i < num_points_; ++i) table[py::str("y_" + std::to_string(i))] = Array(y_[static_cast<size_t>(i)]);
    for (size_t c = 0; c < names_.size(); ++c) table[py::str(names_[c])] = Array(values_[c]);
    py::list messages;
    for (const std::string& m : message_) messages.append(m);
    table["message"] = py::module_::import("numpy").attr("array")(messages, "dtype"_a = "object");
    return table;
  }

 private:
  static py::array_t<double> Array(const std::vector<double>& v) {
    return py::array_t<double>(static_cast<py::ssize_t>(v.size()), v.data());
  }

  int num_points_;
  std::vector<size_t> groups_;
  std::vector<std::string> names_;
  std::vector<int64_t> frame_;
  std::vector<double> timestamp_, confidence_;
  std::vector<bool> success_;
  std::vector<std::string> message_;
  std::vector<std::vector<double>> x_, y_, values_;
};

// RunMeasure(args) -> (exit code, stdout text, stderr text, table dict).
// `args` are `hemiface measure`'s. Ctrl-C in the interpreter stops the run after the frame at
// hand (the CLI's SIGINT behaviour) and is raised as KeyboardInterrupt when it returns.
py::tuple RunMeasure(const std::vector<std::string>& args) {
  std::ostringstream out, err;
  std::atomic<bool> stop{false};
  std::optional<py::error_already_set> interrupt;
  std::unique_ptr<TableSink> table;
  cli::MeasureVideoContext context;
  context.out = &out;
  context.err = &err;
  context.stop = &stop;
  context.progress = [&](const PipelineProgress&) {
    py::gil_scoped_acquire gil;
    if (!interrupt && PyErr_CheckSignals() != 0) {
      interrupt.emplace();
      stop.store(true);
    }
  };
  context.add_sink = [&](const LandmarkScheme& scheme, const std::vector<std::vector<std::string>>& columns) {
    table = std::make_unique<TableSink>(scheme, columns);
    return table.get();
  };
  int code = 0;
  {
    py::gil_scoped_release release;
    code = cli::MeasureVideo(args, context);
  }
  if (interrupt) throw std::move(*interrupt);
  return py::make_tuple(code, out.str(), err.str(), table ? table->ToDict() : py::dict());
}

// An 8-bit BGR (H x W x 3) or grey (H x W) numpy image as a cv::Mat sharing its memory.
cv::Mat ImageFromArray(const py::object& object, py::array_t<uint8_t, py::array::c_style>* keep) {
  if (!py::isinstance<py::array>(object))
    throw py::type_error("image must be a numpy array (H x W x 3, uint8, BGR as cv2.imread gives); got " +
                         std::string(py::str(py::type::of(object).attr("__name__"))));
  const py::array array = py::reinterpret_borrow<py::array>(object);
  if (!array.dtype().is(py::dtype::of<uint8_t>()))
    throw py::type_error("image must be uint8 (8-bit BGR); got dtype " + std::string(py::str(array.dtype())));
  if (!(array.ndim() == 2 || (array.ndim() == 3 && array.shape(2) == 3)))
    throw py::value_error("image must be H x W x 3 (BGR) or H x W (grey); got shape " +
                          std::string(py::str(object.attr("shape"))));
  if (array.shape(0) < 1 || array.shape(1) < 1) throw py::value_error("image is empty: shape " + std::string(py::str(object.attr("shape"))));
  *keep = py::array_t<uint8_t, py::array::c_style>::ensure(object);
  const int rows = static_cast<int>(array.shape(0)), cols = static_cast<int>(array.shape(1));
  // The tracker only reads the image (a read-only array is fine).
  cv::Mat image(rows, cols, array.ndim() == 3 ? CV_8UC3 : CV_8UC1, const_cast<uint8_t*>(keep->data()));
  if (array.ndim() == 2) {
    cv::Mat bgr;
    cv::cvtColor(image, bgr, cv::COLOR_GRAY2BGR);
    return bgr;
  }
  return image;
}

py::array_t<double> PointsToArray(const Points& points) {
  py::array_t<double> array({static_cast<py::ssize_t>(points.rows()), py::ssize_t{2}});
  for (Eigen::Index i = 0; i < points.rows(); ++i) {
    array.mutable_at(i, 0) = points(i, 0);
    array.mutable_at(i, 1) = points(i, 1);
  }
  return array;
}

py::object JsonToPython(const nlohmann::json& json) { return py::module_::import("json").attr("loads")(json.dump()); }

// A tracker as `hemiface measure` configures it; frames given one by one are tracked as a
// sequence (each follows the previous one's face) unless new_sequence is set.
class PyTracker {
 public:
  explicit PyTracker(const std::vector<std::string>& args) : tracker_(cli::CreateTrackerFromArgs(args)) {}

  py::object Track(const py::object& object, bool new_sequence) {
    py::array_t<uint8_t, py::array::c_style> keep;
    Frame frame;
    frame.image = ImageFromArray(object, &keep);
    frame.index = next_index_++;
    frame.timestamp_s = static_cast<double>(frame.index) / 25.0;
    frame.starts_sequence = new_sequence || frame.index == 0;
    {
      py::gil_scoped_release release;
      last_ = tracker_->Track(frame);
    }
    if (!last_.success) return py::none();
    return PointsToArray(last_.landmarks.points);
  }

  std::string message() const { return last_.message; }
  double confidence() const { return last_.success ? last_.confidence : 0.0; }
  std::string scheme() const { return tracker_->scheme().name; }
  py::object describe() const { return JsonToPython(tracker_->Describe()); }

 private:
  std::unique_ptr<Tracker> tracker_;
  int64_t next_index_ = 0;
  TrackResult last_;
};

// procrustes_asymmetry(landmarks, regions, points, weights, include_midline) -> {column: value}
py::dict ProcrustesAsymmetry(const py::object& object, const std::vector<std::string>& regions, const std::vector<int>& points,
                             const std::map<std::string, double>& weights, bool include_midline) {
  const LandmarkScheme scheme = LandmarkScheme::IBug68();
  const py::array array = py::array::ensure(object);
  if (!array) throw py::type_error("landmarks must be a numeric 68 x 2 array (x, y in pixels)");
  if (array.ndim() != 2 || array.shape(0) != scheme.num_points || array.shape(1) != 2)
    throw py::value_error("landmarks must be 68 x 2 (iBUG 68 points, x and y in pixels); got shape " +
                          std::string(py::str(array.attr("shape"))));
  const py::str kind = array.dtype().attr("kind");
  if (std::string(kind) != "f" && std::string(kind) != "i" && std::string(kind) != "u")
    throw py::type_error("landmarks must be numbers; got dtype " + std::string(py::str(array.dtype())));
  const auto values = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(array);
  Points p(scheme.num_points, 2);
  for (int i = 0; i < scheme.num_points; ++i) {
    p(i, 0) = values.at(i, 0);
    p(i, 1) = values.at(i, 1);
    if (!std::isfinite(p(i, 0)) || !std::isfinite(p(i, 1)))
      throw py::value_error("landmark " + std::to_string(i) + " is not finite (NaN or infinity)");
  }
  // The measure leaves the normalised columns NaN without a scale (a frame's empty fields in
  // frames.csv); for one face given by hand that is an error in the input.
  if (!((p.row(scheme.normalisation_a) - p.row(scheme.normalisation_b)).norm() > 0))
    throw Error(ErrorKind::kData, "no procrustes asymmetry for these landmarks: the outer eye corners (points " +
                                      std::to_string(scheme.normalisation_a) + " and " +
                                      std::to_string(scheme.normalisation_b) + ") coincide, so there is no inter-ocular distance");
  ProcrustesAsymmetryOptions options;
  options.regions = regions;
  options.points = points;
  options.region_weights = weights;
  options.include_midline = include_midline;
  const std::unique_ptr<hemiface::Measure> measure = CreateProcrustesAsymmetry(options, scheme);
  TrackResult track;
  track.success = true;
  track.landmarks = Landmarks::AllVisible(p);
  const MeasureResult result = measure->Compute(Frame(), track);
  if (!result.valid) throw Error(ErrorKind::kData, "no procrustes asymmetry for these landmarks: " + result.message);
  py::dict out;
  const std::vector<std::string> names = measure->ColumnNames();
  for (size_t c = 0; c < names.size() && c < result.values.size(); ++c) out[py::str(names[c])] = result.values[c];
  return out;
}

}  // namespace
}  // namespace hemiface::python

PYBIND11_MODULE(_hemiface, m) {
  using namespace hemiface::python;
  m.doc() = "C++ side of the hemiface package; use `import hemiface`.";
  m.attr("__version__") = hemiface::kVersion;
  // The exit codes of runs that ended with incomplete results (framework/util/errors.h), which
  // measure() turns into a warning, NoFaceError or KeyboardInterrupt.
  m.attr("_EXIT_TRUNCATED") = hemiface::kExitTruncated;
  m.attr("_EXIT_NO_FACE") = hemiface::kExitNoFace;
  m.attr("_EXIT_INTERRUPTED") = hemiface::kExitInterrupted;

  g_exceptions.base = NewException(m, "Error", PyExc_Exception,
                                   "A hemiface error: the message is the line the CLI prints after 'hemiface: '.");
  g_exceptions.usage = NewException(m, "UsageError", Bases(g_exceptions.base, PyExc_ValueError),
                                    "Bad option, tracker or measure name (CLI exit code 2).");
  g_exceptions.input = NewException(m, "InputError", Bases(g_exceptions.base, PyExc_OSError),
                                    "Input missing, unreadable, or not a video or image folder (exit code 3).");
  g_exceptions.model = NewException(m, "ModelError", g_exceptions.base, "Model file missing, corrupt or of another scheme (exit code 4).");
  g_exceptions.output = NewException(m, "OutputError", Bases(g_exceptions.base, PyExc_OSError),
                                     "Output folder not creatable or not writable (exit code 5).");
  g_exceptions.data = NewException(m, "DataError", Bases(g_exceptions.base, PyExc_ValueError),
                                   "Input readable but its content invalid (exit code 6).");
  g_exceptions.no_face = NewException(m, "NoFaceError", g_exceptions.base, "No face in any frame (exit code 8).");
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const hemiface::Error& e) {
      PyErr_SetString(ExceptionFor(e.kind()), e.what());
    }
  });

  m.def("_measure", &RunMeasure, py::arg("args"),
        "Runs `hemiface measure ARGS`; returns (exit code, its stdout, its stderr, the per-frame table).");
  py::class_<PyTracker>(m, "_Tracker")
      .def(py::init<const std::vector<std::string>&>(), py::arg("args"))
      .def("track", &PyTracker::Track, py::arg("image"), py::arg("new_sequence") = false)
      .def_property_readonly("message", &PyTracker::message)
      .def_property_readonly("confidence", &PyTracker::confidence)
      .def_property_readonly("scheme", &PyTracker::scheme)
      .def("describe", &PyTracker::describe);
  m.def("_procrustes_asymmetry", &ProcrustesAsymmetry, py::arg("landmarks"), py::arg("regions"), py::arg("points"),
        py::arg("weights"), py::arg("include_midline"));
}
