// Writes the tiny valid model seeds (model_seeds.h) into a corpus folder:
//   make_model_seeds DIR  ->  DIR/aam_model_fuzz/tiny.aam, DIR/asm_model_fuzz/tiny.asm,
//                             DIR/dlib_predictor_fuzz/tiny.dat
// scripts/fuzz.sh runs it on its working copy of fuzz/corpus; the seeds are not committed.

#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>

#include "fuzz/model_seeds.h"

namespace {

bool Write(const std::filesystem::path& path, const std::string& bytes) {
  std::filesystem::create_directories(path.parent_path());
  std::ofstream out(path, std::ios::binary);
  out << bytes;
  return static_cast<bool>(out);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: make_model_seeds DIR\n";
    return 2;
  }
  const std::filesystem::path dir = argv[1];
  const bool ok = Write(dir / "aam_model_fuzz" / "tiny.aam", hemiface::fuzz::TinyAamModelBytes()) &&
                  Write(dir / "asm_model_fuzz" / "tiny.asm", hemiface::fuzz::TinyAsmModelBytes()) &&
                  Write(dir / "dlib_predictor_fuzz" / "tiny.dat", hemiface::fuzz::TinyDlibPredictorBytes());
  if (!ok) {
    std::cerr << "make_model_seeds: cannot write under " << dir << "\n";
    return 1;
  }
  return 0;
}
