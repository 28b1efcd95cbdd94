// Example: the Procrustes asymmetry of one annotated face, using hemiface as a library.
//
//   asymmetry_of_pts FACE.pts
//
// Reads an iBUG 68-point .pts file and prints every value of the procrustes measure.

#include <iostream>

#include "framework/io/pts_io.h"
#include "framework/util/errors.h"
#include "measures/builtin_measures.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: asymmetry_of_pts FACE.pts\n";
    return 2;
  }
  try {
    hemiface::MeasureRegistry registry("measure");
    hemiface::RegisterBuiltinMeasures(&registry);
    const hemiface::MeasureConfig config;  // iBUG 68, default options
    std::unique_ptr<hemiface::Measure> measure = registry.Get("procrustes").create(config);

    hemiface::TrackResult track;
    track.success = true;
    track.landmarks = hemiface::Landmarks::AllVisible(hemiface::ReadPts(argv[1], config.scheme.num_points));
    const hemiface::MeasureResult result = measure->Compute(hemiface::Frame(), track);
    if (!result.valid) {
      std::cerr << "asymmetry_of_pts: " << result.message << "\n";
      return 6;
    }
    const std::vector<std::string> names = measure->ColumnNames();
    for (size_t i = 0; i < names.size(); ++i) std::cout << names[i] << " " << result.values[i] << "\n";
    return 0;
  } catch (const hemiface::Error& e) {
    std::cerr << "asymmetry_of_pts: " << e.what() << "\n";
    return hemiface::ExitCode(e.kind());
  }
}
