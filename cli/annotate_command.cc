// `hemiface annotate DIR [--port P] [--open]`: review and correct the .pts landmarks of a
// folder of images (the `select-frames` output) in a local web page.

#include <iostream>

#include "cli/annotate_server.h"
#include "cli/commands.h"
#include "cli/option_parsing.h"
#include "framework/training/annotation_folder.h"
#include "framework/util/errors.h"

namespace hemiface::cli {

int RunAnnotate(const std::vector<std::string>& args) {
  std::string folder_path;
  AnnotateServerOptions server;
  po::options_description options("Options");
  options.add_options()
      ("help,h", "show this help")
      ("folder", po::value(&folder_path), "folder of images with .pts files beside them (select-frames --out)")
      ("port,p", po::value(&server.port)->default_value(server.port), "port on 127.0.0.1 (0: any free port)")
      ("open", po::bool_switch(&server.open_browser), "open the page in the default browser (xdg-open)");
  po::positional_options_description positional;
  positional.add("folder", 1);
  po::variables_map vm;
  ParseStrict("annotate", args, options, positional, &vm);
  if (vm.count("help")) {
    std::cout << "usage: hemiface annotate DIR [--port P] [--open]\n\n"
                 "Serves a page on 127.0.0.1 to review and correct the landmarks of the images of DIR that\n"
                 "have a .pts file (300-W, 1-based): drag points, zoom (wheel) and pan, undo/redo, a mirror\n"
                 "guide. Saving writes NAME.pts through a temporary file and a rename, keeps the first\n"
                 "original as NAME.pts.orig and records the review in DIR/annotations.json (train reports\n"
                 "how many of its images were corrected). The URL carries a random token that every request\n"
                 "needs. Ctrl-C stops the server. See docs/annotate.md.\n"
              << options << "\n";
    return 0;
  }
  if (folder_path.empty()) throw Error(ErrorKind::kUsage, "missing DIR (see 'hemiface annotate --help')");
  std::string error;
  if (!server.Check(&error)) throw Error(ErrorKind::kUsage, error);
  AnnotationFolder folder(folder_path);
  return ServeAnnotations(&folder, server, std::cout);
}

}  // namespace hemiface::cli
