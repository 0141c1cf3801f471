#pragma once

#include <stdexcept>
#include <string>

#include "io/input_checks.hpp"

namespace slamlab {

// A dataset or log file that cannot be read: missing, or a malformed line. The message
// names the file and, where there is one, the line ("path:12: expected 4 columns, found 3"),
// so the command can print it as is and exit with status 2. The message is made printable
// (control bytes and invalid UTF-8 escaped): a NUL in a field cannot cut it short.
class ReplayInputError : public std::runtime_error {
 public:
  ReplayInputError(const std::string& path, int line, const std::string& what)
      : std::runtime_error(input_checks::printable(
            path + (line > 0 ? ":" + std::to_string(line) : std::string()) + ": " + what)),
        path_(path),
        line_(line) {}

  const std::string& path() const { return path_; }
  int line() const { return line_; }  // 0: the file as a whole

 private:
  std::string path_;
  int line_ = 0;
};

}  // namespace slamlab
