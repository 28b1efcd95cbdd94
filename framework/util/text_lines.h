#pragma once
// Line-by-line reading of hemiface's own text formats (the 3-D face model and mesh files):
// blank lines and lines starting with '#' are skipped; line numbers count every line, for
// messages.

#include <istream>
#include <string>

namespace hemiface {

class CommentedLineReader {
 public:
  explicit CommentedLineReader(std::istream& in) : in_(in) {}

  // The next line that is neither blank nor a comment; false at the end.
  bool Next(std::string* line) {
    while (std::getline(in_, *line)) {
      ++line_number_;
      if (!line->empty() && (*line)[0] != '#') return true;
    }
    return false;
  }

  int line_number() const { return line_number_; }  // of the line Next returned last

 private:
  std::istream& in_;
  int line_number_ = 0;
};

}  // namespace hemiface
